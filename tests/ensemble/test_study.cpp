// Study files: every invalid fixture gives exactly its expected error; the normalised spec
// round-trips; the sweep expands to the Cartesian product; one realisation is the same for any
// thread count.
#include "engine/core/error.hpp"
#include "ensemble/realisation/realisation.hpp"
#include "ensemble/study/reader.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace sdem;

namespace {
std::string study_slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

namespace {
// The path as a filesystem path: GCC 12 warns falsely (-Warray-bounds) on some inlined
// std::string + literal concatenations.
std::string tiny_study() { return (std::filesystem::path(SDEM_TEST_DATA) / "studies" / "tiny.json").string(); }
}  // namespace

TEST_CASE("Every invalid study fixture gives its exact error", "[study][input]") {
  const std::filesystem::path dir = std::filesystem::path(SDEM_TEST_DATA) / "invalid";
  int fixtures = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    ++fixtures;
    const std::string expected = study_slurp(std::filesystem::path(entry.path()).replace_extension(".txt"));
    INFO(entry.path().filename().string());
    try {
      read_study_file(entry.path().string());
      FAIL("no error");
    } catch (const InputError& e) {
      // Messages of the JSON reader start with the file's path: FIXTURE in the expected text.
      std::string what = e.what();
      for (std::size_t at; (at = what.find(entry.path().string())) != std::string::npos;)
        what.replace(at, entry.path().string().size(), "FIXTURE");
      CHECK(what == expected);
    }
  }
  CHECK(fixtures >= 10);
}

TEST_CASE("The normalised study round-trips and the sweep is a Cartesian product", "[study]") {
  const StudySpec spec = read_study_file(tiny_study());
  const nlohmann::json normal = to_json(spec);
  std::vector<std::string> errors;
  const StudySpec again = parse_study(normal, errors);
  CHECK(errors.empty());
  CHECK(to_json(again) == normal);
  CHECK(normal["particles"]["radius"]["truncation_sds"] == 2.0);  // defaults are filled in
  CHECK(normal["wall_material"]["friction"] == 0.0);
  // Two parameters: 2 x 3 cases, the first parameter slowest.
  StudySpec two = spec;
  two.sweep.push_back({"/material/friction", {0.1, 0.2, 0.3}});
  const auto cases = expand_cases(two);
  REQUIRE(cases.size() == 6);
  CHECK(cases[0].parameters == nlohmann::json({{"/roughness/relative", 0.0}, {"/material/friction", 0.1}}));
  CHECK(cases[4].parameters == nlohmann::json({{"/roughness/relative", 0.005}, {"/material/friction", 0.2}}));
  CHECK(cases[4].spec.roughness.relative == 0.005);
  CHECK(cases[4].spec.material.friction == 0.2);
}

TEST_CASE("A realisation is the same for 1 and 2 threads, and paired across cases", "[study][determinism]") {
  const auto source = GENERATE(RoughCoefficients::table, RoughCoefficients::gw_solver);
  INFO("coefficients " << to_string(source));
  StudySpec spec = read_study_file(tiny_study());
  const auto cases = expand_cases(spec);
  StudySpec one = cases[1].spec, two = cases[1].spec;
  std::get<RoughGwParams>(one.law).coefficients = source;
  two.law = one.law;
  one.threads = 1;
  two.threads = 2;
  const RealisationResult a = run_realisation(one, spec.seed, 1, 0);
  const RealisationResult b = run_realisation(two, spec.seed, 1, 0);
  REQUIRE(a.records.size() == 3);  // end of isotropic, 0.005, 0.01
  REQUIRE(b.records.size() == a.records.size());
  for (std::size_t i = 0; i < a.records.size(); ++i) {
    CHECK(a.records[i].step == b.records[i].step);
    CHECK(std::memcmp(a.records[i].stress_contacts.data(), b.records[i].stress_contacts.data(), 9 * sizeof(double)) ==
          0);
    CHECK(a.records[i].porosity == b.records[i].porosity);
  }
  // Another replicate draws another specimen.
  const RealisationResult c = run_realisation(one, spec.seed, 1, 1);
  CHECK(c.records.front().porosity != a.records.front().porosity);
}

TEST_CASE("VTK snapshots at chosen strains", "[study][vtk]") {
  StudySpec spec = read_study_file(tiny_study());
  const auto dir = std::filesystem::temp_directory_path() / ("sdem_test_vtk_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  spec.vtk_directory = dir.string();
  spec.vtk_strains = {0.0, 0.01};
  const auto cases = expand_cases(spec);
  StudySpec c = cases[1].spec;
  c.vtk_directory = dir.string();
  c.vtk_strains = {0.0, 0.01};
  run_realisation(c, spec.seed, 1, 0);
  for (const char* kind : {"spheres", "contacts", "walls", "cell"}) {
    CHECK(std::filesystem::exists(dir / (std::string("case1_rep0_isotropic_0.0000_") + kind + ".vtp")));
    CHECK(std::filesystem::exists(dir / (std::string("case1_rep0_oedometer_0.0100_") + kind + ".vtp")));
    CHECK_FALSE(std::filesystem::exists(dir / (std::string("case1_rep0_oedometer_0.0050_") + kind + ".vtp")));
  }
  // The collection lists both snapshots' four files, by strain.
  std::ifstream pvd(dir / "case1_rep0.pvd");
  std::stringstream text;
  text << pvd.rdbuf();
  const std::string collection = text.str();
  CHECK(std::count(collection.begin(), collection.end(), '\n') == 3 + 8 + 2);
  CHECK(collection.find("case1_rep0_isotropic_0.0000_spheres.vtp") <
        collection.find("case1_rep0_oedometer_0.0100_contacts.vtp"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("A sweep of mu with the gw-solver source reaches beyond the paper's range", "[study][gw]") {
  // studies/mu-sweep.json: /contact/mu = 0.5 ... 100 with gw-solver (one mu for spheres and walls).
  const StudySpec spec =
      read_study_file((std::filesystem::path(SDEM_SOURCE_DIR) / "studies" / "mu-sweep.json").string());
  REQUIRE(std::holds_alternative<RoughGwParams>(spec.law));
  CHECK(std::get<RoughGwParams>(spec.law).coefficients == RoughCoefficients::gw_solver);
  const auto cases = expand_cases(spec);
  REQUIRE(cases.size() == 4);
  CHECK(std::get<RoughGwParams>(cases.front().spec.law).mu == 0.5);
  CHECK(std::get<RoughGwParams>(cases.back().spec.law).mu == 100.0);
}

TEST_CASE("Linked keys take their source's value in every case, after the sweep", "[study][links]") {
  // A sweep of the spheres' modulus with the walls' modulus linked to it; the walls' density
  // linked to the spheres' (not swept). The links are part of the normalised study.
  nlohmann::json doc = nlohmann::json::parse(R"({
    "particles": {"count": 60}, "stages": [{"type": "isotropic"}],
    "material": {"density": 2000},
    "sweep": {"/material/youngs_modulus": [1e8, 3e8, 7e8]},
    "links": {"/wall_material/youngs_modulus": "/material/youngs_modulus",
              "/wall_material/density": "/material/density",
              "/wall_material/restitution": "/wall_material/poisson_ratio",
              "/wall_material/poisson_ratio": "/material/poisson_ratio"}})");
  std::vector<std::string> errors;
  const StudySpec spec = parse_study(doc, errors);
  REQUIRE(errors.empty());
  const auto cases = expand_cases(spec);
  REQUIRE(cases.size() == 3);
  const double swept[3] = {1e8, 3e8, 7e8};
  for (std::size_t c = 0; c < 3; ++c) {
    CHECK(cases[c].spec.material.youngs_modulus == swept[c]);
    CHECK(cases[c].spec.wall_material.youngs_modulus == swept[c]);
    CHECK(cases[c].spec.wall_material.density == 2000.0);
    // A chain: restitution <- poisson_ratio <- the spheres' poisson_ratio (0.3 by default).
    CHECK(cases[c].spec.wall_material.poisson_ratio == 0.3);
    CHECK(cases[c].spec.wall_material.restitution == 0.3);
    CHECK(cases[c].parameters.size() == 1);  // only the swept key is a parameter of the case
  }
  const nlohmann::json normal = to_json(spec);
  CHECK(normal.at("links").size() == 4);
  std::vector<std::string> again_errors;
  CHECK(to_json(parse_study(normal, again_errors)) == normal);
  // Without links the normalised form has no "links" key (databases of earlier studies match).
  doc.erase("links");
  std::vector<std::string> plain_errors;
  CHECK_FALSE(to_json(parse_study(doc, plain_errors)).contains("links"));
}

TEST_CASE("A sweep over the normal law gives each case its own law's defaults", "[study]") {
  std::ifstream in(tiny_study());
  nlohmann::json doc = nlohmann::json::parse(in);
  doc["contact"] = {{"normal", "rough-gw"}};
  doc["sweep"] = {{"/contact/normal", {"hertz", "rough-gw"}}};
  std::vector<std::string> errors;
  const StudySpec spec = parse_study(doc, errors);
  REQUIRE(errors.empty());
  const std::vector<StudyCase> cases = expand_cases(spec);  // threw before: hertz "has no parameter mu"
  REQUIRE(cases.size() == 2);
  CHECK(std::holds_alternative<HertzNormal::Params>(cases[0].spec.law));
  REQUIRE(std::holds_alternative<RoughGwParams>(cases[1].spec.law));
  CHECK(std::get<RoughGwParams>(cases[1].spec.law) == RoughGwParams{});
  CHECK(to_json(cases[0].spec)["contact"] == nlohmann::json({{"normal", "hertz"}, {"rolling", false}}));
  // A parameter the study gives itself stays, and the hertz case refuses it by name.
  doc["contact"]["mu"] = 12.0;
  errors.clear();
  const StudySpec with_mu = parse_study(doc, errors);
  REQUIRE(errors.empty());
  CHECK_THROWS_WITH(expand_cases(with_mu), Catch::Contains("/contact/mu: the hertz law has no parameter mu"));
  // Swept together with the law, it stays where the sweep puts it.
  doc["contact"].erase("mu");
  doc["sweep"] = {{"/contact/normal", {"rough-gw", "hertz"}}, {"/contact/coefficients", {"closed-form"}}};
  errors.clear();
  const StudySpec swept = parse_study(doc, errors);
  REQUIRE(errors.empty());
  CHECK_THROWS_WITH(expand_cases(swept), Catch::Contains("the hertz law has no parameter coefficients"));
}
