// Every reference of the form docs/X.md, "Section" in the tree (code comments, docs, scripts,
// studies, test data) names a file that exists and a heading of it that contains the quoted
// text; and docs/PERFORMANCE.md stays a page for users (at most 250 lines).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
// GCC 12 at -O1 with the sanitizers warns -Wmaybe-uninitialized inside libstdc++'s <regex> (its
// NFA states' std::function members, a false positive): silenced for that header alone.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <regex>
#pragma GCC diagnostic pop
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Lower case, an en dash read as a hyphen (headings write Greenwood–Williamson, comments
// Greenwood-Williamson).
std::string lower(std::string s) {
  for (auto at = s.find("\u2013"); at != std::string::npos; at = s.find("\u2013", at)) s.replace(at, 3, "-");
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// The text with each line's comment marker (//, ///, #, *) and the line breaks between them
// taken out, so that a reference broken over two comment lines reads as one.
std::string joined(const std::string& text) {
  static const std::regex marker(R"(\n[ \t]*(///?|#|\*)?[ \t]*)");
  return std::regex_replace(text, marker, " ");
}

// The headings of a Markdown file, lower case, backticks removed.
std::vector<std::string> headings(const fs::path& md) {
  std::vector<std::string> out;
  std::istringstream in(read_file(md));
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] == '#') {
      line.erase(std::remove(line.begin(), line.end(), '`'), line.end());
      out.push_back(lower(line));
    }
  return out;
}

}  // namespace

TEST_CASE("Every docs/X.md, \"Section\" reference in the tree resolves", "[docs]") {
  const fs::path root = SDEM_SOURCE_DIR;
  const std::regex reference(R"re((docs/[A-Za-z0-9_/.-]+\.md), "([^"]+)")re");
  std::vector<fs::path> files = {root / "README.md"};
  for (const char* dir : {"engine", "ensemble", "tests", "bench", "docs", "scripts", "studies"})
    for (const auto& e : fs::recursive_directory_iterator(root / dir)) {
      if (!e.is_regular_file() || e.file_size() > 2'000'000) continue;
      const std::string ext = e.path().extension().string();
      if (ext == ".sqlite" || ext == ".png" || ext == ".csv" || e.path().filename() == "test_doc_references.cpp")
        continue;
      files.push_back(e.path());
    }
  int references = 0;
  std::set<std::string> broken;
  for (const fs::path& f : files) {
    const std::string text = joined(read_file(f));
    for (auto it = std::sregex_iterator(text.begin(), text.end(), reference); it != std::sregex_iterator(); ++it) {
      ++references;
      const fs::path target = root / (*it)[1].str();
      const std::string section = lower((*it)[2].str());
      const std::string where = fs::relative(f, root).string() + ": " + (*it)[0].str();
      if (!fs::exists(target)) {
        broken.insert(where + " (no such file)");
        continue;
      }
      const auto h = headings(target);
      if (std::none_of(h.begin(), h.end(), [&](const std::string& s) { return s.find(section) != std::string::npos; }))
        broken.insert(where + " (no heading of it contains the text)");
    }
  }
  for (const std::string& b : broken) UNSCOPED_INFO(b);
  CHECK(broken.empty());
  CHECK(references >= 30);
}

TEST_CASE("docs/PERFORMANCE.md is a page for users: at most 250 lines", "[docs]") {
  const std::string text = read_file(fs::path(SDEM_SOURCE_DIR) / "docs" / "PERFORMANCE.md");
  REQUIRE_FALSE(text.empty());
  CHECK(std::count(text.begin(), text.end(), '\n') <= 250);
}
