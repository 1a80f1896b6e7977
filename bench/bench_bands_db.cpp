// Writes a synthetic result database for the scale figures of `sdem bands` and `sdem summary`
// (docs/PERFORMANCE.md): CASES cases x REPLICATES realisations x POINTS records (the isotropic
// end and POINTS - 1 oedometer grid points), every record quantity, through the same store code
// as `sdem run` (one transaction per realisation). Values: a mean curve, a random offset per
// realisation and a random wiggle, as in the coverage experiment.
//   bench_bands_db OUT.db [cases = 4] [replicates = 2500] [points = 100]
// Then, e.g.: /usr/bin/time -v build/sdem bands --db OUT.db --quantity porosity --kind simultaneous
#include "ensemble/io/random_stream.hpp"
#include "ensemble/store/store.hpp"
#include "ensemble/study/reader.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

using namespace sdem;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_bands_db OUT.db [cases] [replicates] [points]\n");
    return 2;
  }
  const std::string out = argv[1];
  const int cases = argc > 2 ? std::atoi(argv[2]) : 4;
  const int replicates = argc > 3 ? std::atoi(argv[3]) : 2500;
  const int points = argc > 4 ? std::atoi(argv[4]) : 100;
  nlohmann::json doc = {
      {"name", "bands-scale"},
      {"realisations", replicates},
      {"stages",
       {{{"type", "isotropic"}}, {{"type", "oedometer"}, {"final_strain", 0.2}, {"record_every", 0.2 / (points - 1)}}}},
      {"sweep", {{"/roughness/relative", nlohmann::json::array()}}}};
  for (int c = 0; c < cases; ++c) doc["sweep"]["/roughness/relative"].push_back(0.0025 * c);
  std::vector<std::string> errors;
  const StudySpec spec = parse_study(doc, errors);
  if (!errors.empty()) {
    std::fprintf(stderr, "%s\n", errors.front().c_str());
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<StudyCase> study_cases = expand_cases(spec);
  ResultStore store(out, spec, study_cases, true);
  for (int c = 0; c < cases; ++c)
    for (int r = 0; r < replicates; ++r) {
      RandomStream rs(1, static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(r), StreamId::other);
      const double offset = 0.01 * rs.normal(), a = 0.01 * rs.normal(), b = 0.01 * rs.normal();
      RealisationResult res;
      for (int j = 0; j < points; ++j) {
        LabRecord rec;
        rec.stage = j == 0 ? "isotropic" : "oedometer";
        rec.stage_index = j == 0 ? 0 : 1;
        const double x = j * 0.2 / (points - 1);
        rec.nominal_strain = rec.axial_strain = x;
        rec.porosity = 0.4 - 0.05 * x + offset + a * std::cos(3.0 * x) + b * std::sin(3.0 * x);
        rec.stress_contacts = Mat3::Identity() * (1e5 * (1.0 + 40.0 * x) * (1.0 + offset));
        rec.coordination.mean = 4.5 + 10.0 * x + offset;
        res.records.push_back(rec);
      }
      res.stages.resize(2);
      store.write(c, r, 1, &res, "", 1.0);
    }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %d cases x %d realisations x %d records x %zu quantities in %.1f s\n", out.c_str(), cases,
              replicates, points, record_quantities().size(), s);
  return 0;
}
