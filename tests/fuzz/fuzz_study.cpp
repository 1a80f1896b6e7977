// Fuzzer of the study reader: mutates the shipped studies (byte flips, insertions,
// truncations, duplicated and removed keys, type swaps, huge and non-finite numbers, deep
// nesting, hostile sweeps), seeded, and requires every outcome to be a valid study or a clean
// InputError that names where the problem is (a JSON pointer "/..." or a line) — never another
// exception, a crash, a hang (a per-case alarm) or, in the sanitizer build, a report.
//   sdem_fuzz_study [cases = 10000] [seed = 1] [studies directory = SDEM_SOURCE_DIR/studies]
#include "engine/core/error.hpp"
#include "ensemble/io/random_stream.hpp"
#include "ensemble/study/reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace sdem;
using fuzz::read_bytes;
using fuzz::Rng;
using nlohmann::json;

namespace {

// Every value of a document with its pointer.
void collect(const json& v, const std::string& at, std::vector<std::string>& out) {
  out.push_back(at);
  if (v.is_object())
    for (const auto& [k, x] : v.items()) collect(x, at + "/" + k, out);
  else if (v.is_array())
    for (std::size_t i = 0; i < v.size(); ++i) collect(v[i], at + "/" + std::to_string(i), out);
}

json odd_value(Rng& r) {
  switch (r.below(12)) {
    case 0:
      return nullptr;
    case 1:
      return true;
    case 2:
      return "text";
    case 3:
      return json::array({1, 2, 3});
    case 4:
      return json::object({{"x", 1}});
    case 5:
      return -1;
    case 6:
      return 0;
    case 7:
      return 1e308;
    case 8:
      return -1e308;
    case 9:
      return 4.9e-324;
    case 10:
      return std::numeric_limits<std::int64_t>::max();
    default:
      return 1e-300;
  }
}

std::string structural(const json& base, Rng& r) {
  json doc = base;
  std::vector<std::string> pointers;
  collect(doc, "", pointers);
  const std::string target = pointers[r.below(pointers.size())];
  const json::json_pointer ptr(target);
  switch (r.below(6)) {
    case 0:  // remove a key or element
      if (!target.empty()) {
        json& parent = doc[ptr.parent_pointer()];
        if (parent.is_object())
          parent.erase(ptr.back());
        else if (parent.is_array() && !parent.empty())
          parent.erase(parent.size() - 1);
      }
      break;
    case 1:  // type swap or odd number
      doc[ptr] = odd_value(r);
      break;
    case 2: {  // a sweep of a random key, sometimes a forbidden one or a bad pointer
      json values = json::array();
      const std::size_t n = 1 + r.below(4);
      for (std::size_t i = 0; i < n; ++i)
        values.push_back(r.chance(0.5) ? doc.contains(ptr) ? doc[ptr] : json(1) : odd_value(r));
      const char* odd[] = {"/seed", "/stopping/level", "/a~2b", "", "/stages/-", "/stages/99/type", "/sweep"};
      const std::string key = r.chance(0.7) ? (target.empty() ? "/name" : target) : odd[r.below(7)];
      doc["sweep"][key] = values;
      break;
    }
    case 3:  // a stopping rule with random fields
      doc["stopping"] = {{"quantity", r.chance(0.5) ? "porosity" : "final_porosity"},
                         {"kind", r.chance(0.8) ? "simultaneous" : "prediction"}};
      if (r.chance(0.5)) doc["stopping"]["half_width"] = odd_value(r);
      if (r.chance(0.5)) doc["stopping"]["relative_half_width"] = odd_value(r);
      if (r.chance(0.5)) doc["stopping"]["max_realisations"] = odd_value(r);
      break;
    case 4: {  // another stage
      if (doc.contains("stages") && doc["stages"].is_array()) {
        json st = {{"type", r.chance(0.5) ? "oedometer" : "isotropic"}, {"final_strain", odd_value(r)}};
        if (r.chance(0.5)) st["record_every"] = odd_value(r);
        doc["stages"].push_back(st);
      }
      break;
    }
    default: {  // a number's text replaced by a huge, tiny or non-finite literal
      std::string text = doc.dump(1);
      const char* literals[] = {
          "1e999", "-1e999", "1e-999", "NaN", "Infinity", "-0", "00012", "1.5e+", "99999999999999999999999"};
      const std::size_t at = text.find_first_of("0123456789", r.below(text.size()));
      if (at != std::string::npos) {
        std::size_t end = at;
        while (end < text.size() && std::string("0123456789.eE+-").find(text[end]) != std::string::npos) ++end;
        text.replace(at, end - at, literals[r.below(9)]);
      }
      return text;
    }
  }
  std::string text = doc.dump(1);
  if (r.chance(0.3)) {  // duplicate one key line
    std::vector<std::size_t> lines;
    for (std::size_t i = 0; i + 1 < text.size(); ++i)
      if (text[i] == '\n' && text.find("\": ", i) != std::string::npos) lines.push_back(i + 1);
    if (!lines.empty()) {
      const std::size_t start = lines[r.below(lines.size())], end = text.find('\n', start);
      std::string line = text.substr(start, end - start);
      if (line.find("\": ") != std::string::npos && line.back() != '{' && line.back() != '[') {
        if (line.back() != ',') line += ',';
        text.insert(start, line + "\n");
      }
    }
  }
  return text;
}

std::string bytes(const std::string& base, Rng& r) {
  std::string text = base;
  const std::size_t edits = 1 + r.below(4);
  for (std::size_t e = 0; e < edits && !text.empty(); ++e) {
    const std::size_t at = r.below(text.size());
    switch (r.below(5)) {
      case 0:
        text[at] = static_cast<char>(r.below(256));
        break;
      case 1:
        text.insert(at, 1, "{}[]\",:\\0-e9 \n\x01"[r.below(15)]);
        break;
      case 2:
        text.erase(at, 1 + r.below(8));
        break;
      case 3:
        text.resize(at);
        break;  // truncation
      default:
        text.insert(at, std::string(1 + r.below(200), r.chance(0.5) ? '[' : '{'));
        break;  // nesting
    }
  }
  return text;
}

bool names_a_place(const std::string& message) {
  return message.find('/') != std::string::npos || message.find("line ") != std::string::npos;
}

}  // namespace

int main(int argc, char** argv) {
  const long cases = argc > 1 ? std::atol(argv[1]) : 10000;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  const std::filesystem::path dir = argc > 3 ? argv[3] : std::filesystem::path(SDEM_SOURCE_DIR) / "studies";
  std::vector<std::pair<std::string, std::string>> studies;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    std::stringstream s;
    s << in.rdbuf();
    studies.emplace_back(e.path().filename().string(), s.str());
  }
  std::sort(studies.begin(), studies.end());
  if (studies.empty()) {
    std::fprintf(stderr, "fuzz_study: no studies in %s\n", dir.c_str());
    return 2;
  }
  fuzz::CaseAlarm alarm("fuzz_study", 20);  // generous: the sanitizer build is slow
  long valid = 0, refused = 0, findings = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long c = 0; c < cases; ++c) {
    Rng r{RandomStream(seed, 0, static_cast<std::uint32_t>(c), StreamId::other)};
    const auto& [name, text] = studies[r.below(studies.size())];
    std::string mutated;
    if (r.chance(0.5)) {
      mutated = structural(json::parse(text), r);
      if (r.chance(0.2)) mutated = bytes(mutated, r);
    } else {
      mutated = bytes(text, r);
    }
    alarm.start(static_cast<int>(c));
    try {
      read_study_text(mutated, name);
      ++valid;
    } catch (const InputError& e) {
      ++refused;
      if (!names_a_place(e.what())) {
        ++findings;
        std::fprintf(stderr, "fuzz_study: case %ld (%s): a refusal that names no place: %s\n", c, name.c_str(),
                     e.what());
      }
    } catch (const std::exception& e) {
      ++findings;
      std::fprintf(stderr, "fuzz_study: case %ld (%s): not an InputError: %s\n--- study ---\n%s\n---\n", c,
                   name.c_str(), e.what(), mutated.substr(0, 2000).c_str());
    }
    alarm.stop();
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("fuzz_study: %ld mutated studies (seed %llu) in %.1f s: %ld valid, %ld refused cleanly, %ld findings\n",
              cases, static_cast<unsigned long long>(seed), s, valid, refused, findings);
  return findings == 0 ? 0 : 1;
}
