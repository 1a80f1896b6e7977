#include "ensemble/analysis/equivalence.hpp"

#include "engine/core/error.hpp"
#include "ensemble/store/inspect.hpp"
#include "ensemble/store/queries.hpp"
#include "ensemble/study/reader.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <map>

namespace sdem {
namespace {

// After preparation: scalars of the isotropic stage's end record.
constexpr const char* kPreparation[] = {"porosity_initial", "coordination_initial", "case_I_share_initial",
                                        "case_II_share_initial", "case_III_share_initial"};
// Along the loading: compared as logs at the grid points.
constexpr const char* kLoading[] = {"axial_stress", "mean_stress"};

// One case's values of every compared quantity: (quantity, x) -> replicate -> value.
using EquivalenceValues = std::map<std::pair<std::string, double>, ReplicateValues>;

EquivalenceValues equivalence_values(sql::Database& db, int case_index, const std::vector<double>& strains) {
  EquivalenceValues out;
  for (const char* name : kPreparation)
    if (const auto by_case = load_scalar(db, name, case_index); by_case.count(case_index))
      out[{name, 0.0}] = by_case.at(case_index);
  for (const char* name : kLoading)
    for (const CurveBlock& b : load_curves(db, name, case_index)) {
      if (b.stage == 0) continue;  // the isotropic stage's record
      for (std::size_t j = 0; j < b.x.size(); ++j)
        for (double e : strains)
          if (std::abs(b.x[j] - e) < 1e-9 && !out.count({name, e}))
            for (const auto& [r, v] : b.values[j]) out[{name, e}][r] = v;
    }
  return out;
}

// A case share moves in steps of one contact: 1 / contacts of the baseline's mean specimen
// (coordination Z = 2 contacts / N). 0 where either is unknown.
double share_resolution(const EquivalenceValues& baseline, std::size_t particles) {
  const auto z = baseline.find({"coordination_initial", 0.0});
  if (z == baseline.end() || z->second.empty() || particles == 0) return 0.0;
  double mean = 0.0;
  for (const auto& [r, v] : z->second) mean += v;
  mean /= static_cast<double>(z->second.size());
  const double contacts = 0.5 * mean * static_cast<double>(particles);
  return contacts >= 1.0 ? 1.0 / contacts : 0.0;
}

SettingVerdict verdict(const EquivalenceValues& baseline, const EquivalenceValues& setting, int case_index,
                       std::string label, const EquivalenceOptions& o, std::size_t particles) {
  SettingVerdict s;
  s.case_index = case_index;
  s.label = std::move(label);
  const double share_step = share_resolution(baseline, particles);
  for (const auto& [key, base] : baseline) {
    const auto it = setting.find(key);
    const bool log = key.second > 0.0;
    const bool share = key.first.find("_share") != std::string::npos;
    s.checks.push_back(equivalence_check(key.first, key.second, log, base,
                                         it == setting.end() ? ReplicateValues{} : it->second, o.alpha, o.margin,
                                         share ? share_step : 0.0));
  }
  return s;
}

// The number of spheres of every case, by the case index the database keeps (after a growth that
// added cases it is not the position in the sweep); empty where the stored study does not parse.
std::map<int, std::size_t> particles_by_case(sql::Database& db) {
  std::map<int, std::size_t> out;
  for (const StudyCase& c : stored_cases(db)) out[c.index] = c.spec.count;
  return out;
}

std::size_t particles_of(const std::map<int, std::size_t>& particles, int case_index) {
  const auto it = particles.find(case_index);
  return it == particles.end() ? 0 : it->second;
}

void check_case(const std::map<int, CaseInfo>& cases, int c, const std::string& db, const char* option) {
  if (!cases.count(c))
    throw InputError(std::string(option) + ": no case " + std::to_string(c) + " in " + db + " (its cases are 0 to " +
                     std::to_string(cases.empty() ? -1 : cases.rbegin()->first) + ")");
}

}  // namespace

std::vector<SettingVerdict> equivalence_verdicts(const EquivalenceOptions& o) {
  auto db = open_results(o.db);
  const auto cases = case_info(*db);
  std::vector<SettingVerdict> out;
  if (!o.against.empty()) {
    auto base = open_results(o.against);
    const auto base_cases = case_info(*base);
    std::vector<int> which = o.cases;
    if (which.empty())
      for (const auto& [c, info] : cases) which.push_back(c);
    const std::map<int, std::size_t> particles = particles_by_case(*base);
    for (int c : which) {
      check_case(cases, c, o.db, "--case");
      check_case(base_cases, c, o.against, "--case");
      out.push_back(verdict(equivalence_values(*base, c, o.strains), equivalence_values(*db, c, o.strains), c,
                            cases.at(c).parameters, o, particles_of(particles, c)));
      SettingVerdict& v = out.back();
      v.tested = true;
      v.equivalent = !v.checks.empty();
      for (const EquivalenceCheck& k : v.checks) v.equivalent = v.equivalent && k.equivalent;
    }
    return out;
  }
  check_case(cases, o.baseline, o.db, "--baseline");
  std::vector<int> which = o.cases;
  if (which.empty())
    for (const auto& [c, info] : cases)
      if (c != o.baseline) which.push_back(c);
  const EquivalenceValues baseline = equivalence_values(*db, o.baseline, o.strains);
  const std::size_t particles = particles_of(particles_by_case(*db), o.baseline);
  for (int c : which) {
    check_case(cases, c, o.db, "--case");
    if (c == o.baseline) throw InputError("--case: " + std::to_string(c) + " is the baseline (--baseline)");
    out.push_back(verdict(baseline, equivalence_values(*db, c, o.strains), c, cases.at(c).parameters, o, particles));
  }
  apply_fixed_sequence(out);
  return out;
}

void write_equivalence(const EquivalenceOptions& o, std::ostream& out) {
  if (o.format != "table" && o.format != "json")
    throw InputError("--format: must be table or json (got " + o.format + ")");
  const std::vector<SettingVerdict> v = equivalence_verdicts(o);
  std::string label;
  if (o.against.empty()) {
    auto db = open_results(o.db);
    label = "case " + std::to_string(o.baseline) + " " + case_info(*db).at(o.baseline).parameters + " of " + o.db;
  } else {
    label = "the same case of " + o.against;
  }
  write_equivalence(v, label, o.alpha, o.margin, o.format, out);
}

}  // namespace sdem
