#pragma once
/// What a reader sees in the plots and the report (docs/STUDY.md, "labels"): a case by its
/// parameters' short names and values (`sigma_r = 0.005, mu = 10`, or the study's labels), an axis
/// in the SI unit with the prefix its data call for (`kPa`, `MPa`), and one colour per case.
#include <nlohmann/json.hpp>

#include <string>

namespace sdem {

/// The short name of a study key: sigma_r for /roughness/relative, mu for /contact/mu, ...;
/// the pointer's last token for a key without one.
std::string parameter_name(const std::string& pointer);

/// The unit a study key is declared in (docs/STUDY.md's tables: "Pa", "m", "-"); "-" for a key
/// the tables do not list.
std::string study_key_unit(const std::string& pointer);

/// A case as the plots and the report name it: each parameter as `name = value` (6 significant
/// digits), or the label the study gives that value ("labels"), joined by ", "; "all
/// realisations" for a case without parameters.
std::string case_name(const nlohmann::json& parameters, const nlohmann::json& labels);

/// An axis's unit: values are shown divided by `scale`, in `unit`.
struct AxisUnit {
  std::string unit;
  double scale = 1.0;
};
/// For a quantity in `si_unit` whose largest magnitude is `max_abs`: Pa becomes kPa, MPa or GPa
/// (the largest prefix that keeps the largest value at 1 or more), N and J stay, "-" stays.
AxisUnit axis_unit(const std::string& si_unit, double max_abs);

/// The colour of the case at `rank` (its position among the database's cases), one per case across
/// every figure: a gnuplot colour spec, e.g. "rgb '#1f77b4'".
std::string case_colour(std::size_t rank);

}  // namespace sdem
