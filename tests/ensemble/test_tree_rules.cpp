// The house rules of engine/ and ensemble/ (scripts/check-tree): the tree holds them, and the
// checker finds each kind of breach in a small tree made to break them.
#include "tests/cli_support.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string check_tree(const std::string& root) {
  std::string command = "python3 " SDEM_SOURCE_DIR "/scripts/check-tree";
  if (!root.empty()) command += " --root " + root;
  return command;
}

}  // namespace

TEST_CASE("engine/ and ensemble/ keep their layers, file sizes and function sizes", "[tree]") {
  const sdem::test::CliResult r = sdem::test::run_shell(check_tree("") + " 2>&1");
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK(r.out.find("check-tree: 0 problem(s)") != std::string::npos);
}

TEST_CASE("scripts/check-tree finds an include upwards, a long file and a long function", "[tree]") {
  const fs::path root = fs::temp_directory_path() / ("sdem_check_tree_" + std::to_string(::getpid()));
  fs::remove_all(root);
  write(root / "engine/core/low.hpp", "#pragma once\n#include \"engine/contact/high.hpp\"\n");
  write(root / "engine/contact/high.hpp", "#pragma once\n#include \"engine/core/low.hpp\"\n");
  write(root / "engine/core/up.hpp", "#pragma once\n#include \"ensemble/io/text.hpp\"\n");
  write(root / "ensemble/store/reads.cpp", "#include \"ensemble/cli/app.hpp\"\n#include \"ensemble/io/text.hpp\"\n");
  std::string body = "int long_one(int x) {\n";
  for (int i = 0; i < 125; ++i) body += "  x += " + std::to_string(i) + ";  // { not a brace\n";
  body += "  return x;\n}\nint short_one() { return 1; }\n";
  write(root / "ensemble/io/long.cpp", body);
  std::string big;
  for (int i = 0; i < 510; ++i) big += "// line\n";
  write(root / "ensemble/study/big.hpp", big);
  const sdem::test::CliResult r = sdem::test::run_shell(check_tree(root.string()) + " 2>&1");
  INFO(r.out);
  CHECK(r.code == 1);
  CHECK(r.out.find("engine/core/low.hpp:2: includes engine/contact/high.hpp, a layer above its own") !=
        std::string::npos);
  CHECK(r.out.find("engine/contact/high.hpp") == r.out.find("engine/contact/high.hpp, a layer"));  // down is fine
  CHECK(r.out.find("engine/core/up.hpp:2: the engine includes the ensemble") != std::string::npos);
  CHECK(r.out.find("ensemble/store/reads.cpp:1: includes ensemble/cli/app.hpp, a layer above its own") !=
        std::string::npos);
  CHECK(r.out.find("ensemble/store/reads.cpp:2") == std::string::npos);
  CHECK(r.out.find("ensemble/io/long.cpp:1: a function of 128 lines") != std::string::npos);
  CHECK(r.out.find("ensemble/study/big.hpp: 510 lines") != std::string::npos);
  CHECK(r.out.find("check-tree: 5 problem(s)") != std::string::npos);
}
