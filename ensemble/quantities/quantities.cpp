#include "ensemble/quantities/quantities.hpp"

#include "ensemble/io/text.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sdem {
namespace {

const char* const kStrain = "Strain and porosity";
const char* const kContactStress = "Stress from the contacts (Love-Weber)";
const char* const kWallStress = "Stress on the walls";
const char* const kCoordination = "Coordination";
const char* const kCases = "Contacts in the rough law's cases I, II and III";
const char* const kModuli = "Moduli of the small-strain probes";
const char* const kControl = "Quasi-static control";

double lateral(const Mat3& s) { return 0.5 * (s(0, 0) + s(1, 1)); }
double deviatoric(const LabRecord& r) { return r.stress_contacts(2, 2) - lateral(r.stress_contacts); }
double shear(const Mat3& s, int i, int j) { return 0.5 * (s(i, j) + s(j, i)); }

std::vector<RecordQuantity> make_record_quantities() {
  using R = const LabRecord&;
  const Range real = Range::real, pos = Range::non_negative, unit = Range::unit_interval;
  std::vector<RecordQuantity> q = {
      {"axial_strain", "-",
       "-(H - H0)/H0, H0 at the start of the first loading stage, compression + (actual; the grid point is `x`)",
       kStrain, real, [](R r) { return r.axial_strain; }},
      {"volumetric_strain", "-", "-(V - V0)/V0, V0 at the start of the first loading stage, compression +", kStrain,
       real, [](R r) { return r.volumetric_strain; }},
      {"porosity", "-", "1 - solid volume / sample volume", kStrain, unit, [](R r) { return r.porosity; }},
      {"mean_stress", "Pa", "trace / 3 of the Love-Weber stress (compression +)", kContactStress, real,
       [](R r) { return r.stress_contacts.trace() / 3.0; }},
      {"deviatoric_stress", "Pa", "sigma_zz - (sigma_xx + sigma_yy)/2 of the Love-Weber stress", kContactStress, real,
       deviatoric},
      {"axial_stress", "Pa", "sigma_zz of the Love-Weber stress", kContactStress, real,
       [](R r) { return r.stress_contacts(2, 2); }},
      {"lateral_stress", "Pa", "(sigma_xx + sigma_yy)/2 of the Love-Weber stress", kContactStress, real,
       [](R r) { return lateral(r.stress_contacts); }},
  };
  const char* axes = "xyz";
  for (int i = 0; i < 3; ++i)
    q.push_back({std::string("stress_") + axes[i] + axes[i], "Pa",
                 std::string("sigma_") + axes[i] + axes[i] + " of the Love-Weber stress", kContactStress, real,
                 [i](R r) { return r.stress_contacts(i, i); }});
  for (const auto& [i, j] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}})
    q.push_back({std::string("stress_") + axes[i] + axes[j], "Pa",
                 std::string("sigma_") + axes[i] + axes[j] + ", the symmetric part of the Love-Weber stress",
                 kContactStress, real, [i = i, j = j](R r) { return shear(r.stress_contacts, i, j); }});
  for (int i = 0; i < 3; ++i)
    q.push_back({std::string("wall_stress_") + axes[i] + axes[i], "Pa",
                 std::string("mean normal stress of the ") + axes[i] + " walls (0 without walls on that axis)",
                 kWallStress, real, [i](R r) { return r.stress_walls(i, i); }});
  const std::vector<RecordQuantity> rest = {
      {"coordination", "-", "2C/N over the sphere pairs in the law's reach", kCoordination, pos,
       [](R r) { return r.coordination.mean; }},
      {"mechanical_coordination", "-", "(2C - N1)/(N - N0 - N1): the same without rattlers", kCoordination, pos,
       [](R r) { return r.coordination.mechanical; }},
      {"active_coordination", "-", "2C/N over the contacts that carry a normal force (F_n > 0)", kCoordination, pos,
       [](R r) { return r.coordination.active; }},
      {"case_I_share", "-", "share of the active contacts in case I of eq. 43 (delta >= sigma; every smooth contact)",
       kCases, unit, [](R r) { return r.cases.share[0]; }},
      {"case_II_share", "-", "share of the active contacts in case II of eq. 43 (0 < delta < sigma)", kCases, unit,
       [](R r) { return r.cases.share[1]; }},
      {"case_III_share", "-",
       "share of the active contacts in case III of eq. 43 (-3 sigma < delta <= 0: asperities only)", kCases, unit,
       [](R r) { return r.cases.share[2]; }},
      {"case_I_force", "N", "mean normal force of the case I contacts", kCases, pos,
       [](R r) { return r.cases.mean_normal_force[0]; }},
      {"case_II_force", "N", "mean normal force of the case II contacts", kCases, pos,
       [](R r) { return r.cases.mean_normal_force[1]; }},
      {"case_III_force", "N", "mean normal force of the case III contacts", kCases, pos,
       [](R r) { return r.cases.mean_normal_force[2]; }},
      {"unbalanced", "-", "unbalanced-force ratio: mean net force on a sphere / mean contact force", kControl, pos,
       [](R r) { return r.unbalanced; }},
      {"kinetic_energy", "J", "translational + rotational kinetic energy of the fluctuating motion", kControl, pos,
       [](R r) { return r.kinetic_energy; }},
      {"elastic_energy", "J",
       "elastic energy in the contacts: the normal force integrated from the law's reach to the overlap, plus "
       "|F_s|^2 / (2 k_t)",
       kControl, pos, [](R r) { return r.elastic_energy; }},
      {"inertial_number", "-", "edot d_mean sqrt(rho / p), edot the true strain rate v_rel / H", kControl, pos,
       [](R r) { return r.inertial_number; }},
      {"max_overlap", "-", "largest overlap / smaller radius at the record's instant (sphere pairs and wall contacts)",
       kControl, pos, [](R r) { return r.largest_overlap; }},
      {"bulk_modulus", "Pa", "K = dp / d eps_v from two-sided volumetric probes (stiffness stages only)", kModuli, real,
       [](R r) { return r.bulk_modulus; }},
      {"shear_modulus", "Pa", "G from two-sided pure-shear probes (stiffness stages only)", kModuli, real,
       [](R r) { return r.shear_modulus; }},
      {"constrained_modulus", "Pa", "M = d sigma_zz / d eps_zz, lateral strain 0 (stiffness stages only)", kModuli,
       real, [](R r) { return r.constrained_modulus; }},
  };
  q.insert(q.end(), rest.begin(), rest.end());
  return q;
}

// A record quantity at the end of the isotropic stage (the first record) or at the end of the test.
std::function<std::optional<double>(const LabOutcome&)> at_first(const std::string& quantity) {
  const RecordQuantity* q = find_record_quantity(quantity);
  return [read = q->read](const LabOutcome& o) -> std::optional<double> {
    if (o.records.empty()) return std::nullopt;
    return read(o.records.front());
  };
}
std::function<std::optional<double>(const LabOutcome&)> at_last(const std::string& quantity) {
  const RecordQuantity* q = find_record_quantity(quantity);
  return [read = q->read](const LabOutcome& o) -> std::optional<double> {
    if (o.records.empty()) return std::nullopt;
    return read(o.records.back());
  };
}

// Stiffness stages: the least-squares slope of ln modulus against ln measured mean stress.
std::function<std::optional<double>(const LabOutcome&)> exponent_of(double LabRecord::*modulus) {
  return [modulus](const LabOutcome& o) -> std::optional<double> {
    double n = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
    for (const LabRecord& r : o.records) {
      const double m = r.*modulus, p = r.stress_contacts.trace() / 3.0;
      if (r.stage != "stiffness" || !(m > 0.0) || !(p > 0.0)) continue;
      const double x = std::log(p), y = std::log(m);
      n += 1.0;
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
    const double d = n * sxx - sx * sx;
    if (!(n >= 2.0 && d > 0.0)) return std::nullopt;  // only with a stiffness stage
    return (n * sxy - sx * sy) / d;
  };
}

std::vector<ScalarQuantity> make_scalar_quantities() {
  const Range real = Range::real, pos = Range::non_negative, unit = Range::unit_interval;
  const char* const end_iso = " at the end of the isotropic stage";
  std::vector<ScalarQuantity> s = {
      {"porosity_initial", "-", std::string("porosity") + end_iso, unit, at_first("porosity")},
      {"coordination_initial", "-", std::string("coordination") + end_iso, pos, at_first("coordination")},
      {"mechanical_coordination_initial", "-", std::string("mechanical_coordination") + end_iso, pos,
       at_first("mechanical_coordination")},
      {"active_coordination_initial", "-", std::string("active_coordination") + end_iso, pos,
       at_first("active_coordination")},
      {"case_I_share_initial", "-", std::string("case_I_share") + end_iso, unit, at_first("case_I_share")},
      {"case_II_share_initial", "-", std::string("case_II_share") + end_iso, unit, at_first("case_II_share")},
      {"case_III_share_initial", "-", std::string("case_III_share") + end_iso, unit, at_first("case_III_share")},
      {"peak_deviatoric_stress", "Pa", "largest deviatoric_stress over the records of the whole test", real,
       [](const LabOutcome& o) -> std::optional<double> {
         if (o.records.empty()) return std::nullopt;
         double peak = -1e300;
         for (const LabRecord& r : o.records) peak = std::max(peak, deviatoric(r));
         return peak;
       }},
      {"final_axial_stress", "Pa", "axial_stress at the last record", real, at_last("axial_stress")},
      {"final_mean_stress", "Pa", "mean_stress at the last record", real, at_last("mean_stress")},
      {"final_porosity", "-", "porosity at the last record", unit, at_last("porosity")},
      {"final_volumetric_strain", "-", "volumetric_strain at the last record", real, at_last("volumetric_strain")},
      {"final_active_coordination", "-", "active_coordination at the last record", pos, at_last("active_coordination")},
      {"final_case_I_share", "-", "case_I_share at the last record", unit, at_last("case_I_share")},
      {"final_case_II_share", "-", "case_II_share at the last record", unit, at_last("case_II_share")},
      {"final_case_III_share", "-", "case_III_share at the last record", unit, at_last("case_III_share")},
      {"max_inertial_number", "-",
       "largest inertial_number recorded: above the stage's max_inertial_number the test was not quasi-static", pos,
       [](const LabOutcome& o) -> std::optional<double> {
         if (o.records.empty()) return std::nullopt;
         double m = 0.0;
         for (const LabRecord& r : o.records) m = std::max(m, r.inertial_number);
         return m;
       }},
      {"max_inertial_number_isotropic", "-",
       "largest inertial number of the isotropic stage, every step, from the target pressure", pos,
       [](const LabOutcome& o) -> std::optional<double> {
         if (o.records.empty()) return std::nullopt;
         return o.stages.empty() ? 0.0 : o.stages.front().peak_inertial_number;
       }},
      {"peak_overlap", "-",
       "largest overlap / smaller radius over the realisation, every step (how close it came to "
       "simulation/max_overlap)",
       pos,
       [](const LabOutcome& o) -> std::optional<double> {
         if (o.records.empty()) return std::nullopt;
         return o.peak_overlap;
       }},
      {"bulk_modulus_exponent", "-",
       "least-squares slope of ln bulk_modulus against ln mean_stress over the stiffness stages' records", real,
       exponent_of(&LabRecord::bulk_modulus)},
      {"shear_modulus_exponent", "-", "the same for shear_modulus", real, exponent_of(&LabRecord::shear_modulus)},
      {"constrained_modulus_exponent", "-", "the same for constrained_modulus", real,
       exponent_of(&LabRecord::constrained_modulus)},
  };
  return s;
}

template <class Q>
const Q* find_in(const std::vector<Q>& list, std::string_view name) noexcept {
  const auto it = std::find_if(list.begin(), list.end(), [&](const Q& q) { return q.name == name; });
  return it == list.end() ? nullptr : &*it;
}

template <class Q>
void append_names(std::string& out, const std::vector<Q>& list) {
  for (const Q& q : list) out += (out.empty() ? "" : ", ") + q.name;
}

}  // namespace

std::string_view range_name(Range r) noexcept {
  switch (r) {
    case Range::non_negative:
      return "[0, inf)";
    case Range::unit_interval:
      return "[0, 1]";
    case Range::real:
      break;
  }
  return "real";
}

const std::vector<RecordQuantity>& record_quantities() {
  static const std::vector<RecordQuantity> q = make_record_quantities();
  return q;
}

const std::vector<ScalarQuantity>& scalar_quantities() {
  static const std::vector<ScalarQuantity> s = make_scalar_quantities();
  return s;
}

const RecordQuantity* find_record_quantity(std::string_view name) noexcept {
  return find_in(record_quantities(), name);
}
const ScalarQuantity* find_scalar_quantity(std::string_view name) noexcept {
  return find_in(scalar_quantities(), name);
}

std::string record_quantity_list() {
  std::string out;
  append_names(out, record_quantities());
  return out;
}

std::string quantity_list() {
  std::string out;
  append_names(out, scalar_quantities());
  append_names(out, record_quantities());
  return out;
}

std::vector<std::pair<std::string, double>> realisation_scalars(const LabOutcome& outcome) {
  std::vector<std::pair<std::string, double>> out;
  for (const ScalarQuantity& s : scalar_quantities())
    if (const std::optional<double> v = s.read(outcome)) out.emplace_back(s.name, *v);
  return out;
}

std::string records_csv(const std::vector<LabRecord>& records) {
  std::string out = "stage,stage_index,x";
  for (const RecordQuantity& q : record_quantities()) out += "," + q.name;
  out += ",step,time\n";
  // Field by field with +=: a chain of + here trips GCC 12's -Wstringop-overflow false positive.
  auto field = [&out](const std::string& text) {
    out += ',';
    out += text;
  };
  for (const LabRecord& r : records) {
    out += csv_field(r.stage);
    field(std::to_string(r.stage_index));
    field(csv_number(r.nominal_strain));
    for (const RecordQuantity& q : record_quantities()) field(csv_number(q.read(r)));
    field(std::to_string(r.step));
    field(csv_number(r.time));
    out += '\n';
  }
  return out;
}

std::string quantity_tables_markdown() {
  std::string out = "| quantity | unit | range | meaning |\n|---|---|---|---|\n";
  for (const RecordQuantity& q : record_quantities())
    out += "| `" + q.name + "` | " + q.unit + " | " + std::string(range_name(q.range)) + " | " + q.meaning + " |\n";
  out += "\n| scalar | unit | range | meaning |\n|---|---|---|---|\n";
  for (const ScalarQuantity& s : scalar_quantities())
    out += "| `" + s.name + "` | " + s.unit + " | " + std::string(range_name(s.range)) + " | " + s.meaning + " |\n";
  return out;
}

}  // namespace sdem
