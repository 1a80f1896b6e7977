// File inputs that are not what a command expects: a character device that never ends
// (/dev/zero), a named pipe nobody writes to, a sparse file past the limit, a directory, a path
// that does not exist. Each is refused at once with exit 2 and a message that names the path, what
// it is and the limit; each run is bounded by timeout(1) (exit 124 would be a hang).
#include "ensemble/io/packing.hpp"
#include "ensemble/study/reader.hpp"
#include "tests/cli_support.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

sdem::test::CliResult bounded(const std::string& args) {
  return sdem::test::run_shell("timeout 10 " SDEM_BINARY " " + args + " 2>&1");
}

fs::path inputs_dir() {
  const fs::path d = fs::temp_directory_path() / ("sdem_file_inputs_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE("A study that is not a regular file of at most 16 MiB is refused at once", "[reliability][input]") {
  const fs::path dir = inputs_dir();
  const std::string limit = std::to_string(sdem::kMaxStudyBytes);
  const fs::path fifo = dir / "study.fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const fs::path sparse = dir / "sparse.json";
  std::ofstream(sparse).put('{');
  fs::resize_file(sparse, 20u << 20);  // 20 MB, mostly a hole
  struct Case {
    std::string path, says;
  };
  for (const Case& c : {Case{"/dev/zero", "a character device"}, Case{fifo.string(), "a named pipe"},
                        Case{sparse.string(), "more than " + limit + " bytes"}, Case{dir.string(), "a directory"},
                        Case{(dir / "missing.json").string(), "cannot read it"}}) {
    const sdem::test::CliResult r = bounded("validate " + c.path);
    INFO(c.path << ": " << r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find(c.path + ": " + c.says) != std::string::npos);
    CHECK(r.out.find("a study file is a regular file of at most " + limit + " bytes") != std::string::npos);
    CHECK(bounded("run " + c.path + " --quiet").code == 2);
  }
}

TEST_CASE("A packing that is not a regular file is refused at once", "[reliability][input]") {
  const fs::path dir = inputs_dir();
  const fs::path fifo = dir / "packing.fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  for (const std::string& path : {std::string("/dev/zero"), fifo.string()}) {
    const sdem::test::CliResult r = bounded("bench --packing " + path + " --steps 1");
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find("a packing file is a regular file of at most " + std::to_string(sdem::kMaxPackingBytes)) !=
          std::string::npos);
  }
  // A packing within the limit still reads.
  std::ofstream(dir / "two.txt") << "# box 0 1 0 1 0 1\n1 0.25 0.5 0.5 0.1\n2 0.75 0.5 0.5 0.1\n";
  CHECK(sdem::read_packing_file((dir / "two.txt").string()).radius.size() == 2);
}

TEST_CASE("An output path that names a pipe or a device is refused, and left as it is", "[reliability][output]") {
  // As root a rename onto a device node replaces it: a write of sdem must never reach one. The
  // test uses a named pipe of its own (and /dev/null, whose node it checks is still a device).
  const fs::path d = fs::temp_directory_path() /
                     ("sdem_file_outputs_" + std::to_string(::getpid()));  // its own: tests run in parallel
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string fifo = (d / "out.fifo").string();
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const std::string db = std::string(SDEM_TEST_DATA "/fixtures/smoke-main.sqlite");
  for (const std::string& target : {fifo, std::string("/dev/null")}) {
    for (const std::string& command :
         {"report --db " + db + " --out " + target, "plot --db " + db + " --quantity porosity --out " + target,
          "gw-table --mu-min 1 --mu-max 2 --mu-points 2 --out " + target}) {
      const sdem::test::CliResult r = bounded(command);
      INFO(command << "\n" << r.out);
      CHECK(r.code == 2);
      CHECK_THAT(r.out, Catch::Contains("not a regular file"));
    }
  }
  struct stat st {};
  REQUIRE(::stat(fifo.c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
  REQUIRE(::stat("/dev/null", &st) == 0);
  CHECK(S_ISCHR(st.st_mode));
  // A path the file system refuses (a file where a directory should be, a name longer than
  // NAME_MAX) is the user's to fix: exit 2 naming the option, not the library's "filesystem
  // error" and exit 1 (the command-line fuzzer found both).
  const std::string too_long(300, 'x');
  for (const std::string& command :
       {"demo --out " + fifo + "/below --particles 8", "demo --out " + fifo + " --particles 8",
        "report --db " + db + " --out " + (d / too_long).string(),
        "plot --db " + db + " --quantity porosity --out " + fifo + "/below.png"}) {
    const sdem::test::CliResult r = bounded(command);
    INFO(command << "\n" << r.out);
    CHECK(r.code == 2);
    CHECK_THAT(r.out, Catch::Contains("--out: "));
    CHECK_THAT(r.out, !Catch::Contains("filesystem error"));
  }
}
