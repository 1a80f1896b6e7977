#include "ensemble/report/names.hpp"

#include "ensemble/io/text.hpp"
#include "ensemble/study/sections.hpp"

#include <array>
#include <cmath>
#include <map>

namespace sdem {

std::string parameter_name(const std::string& pointer) {
  static const std::map<std::string, std::string> names = {
      {"/roughness/relative", "sigma_r"},
      {"/roughness/cv", "cv(sigma)"},
      {"/contact/mu", "mu"},
      {"/contact/normal", "law"},
      {"/material/friction", "friction"},
      {"/material/youngs_modulus", "E"},
      {"/material/poisson_ratio", "nu"},
      {"/material/restitution", "e"},
      {"/material/density", "density"},
      {"/particles/count", "N"},
      {"/particles/radius/relative_sd", "sd(r)/r"},
      {"/specimen/solid_fraction", "solid fraction"},
      {"/simulation/time_step_safety", "dt factor"},
  };
  if (const auto it = names.find(pointer); it != names.end()) return it->second;
  const auto slash = pointer.rfind('/');
  return slash == std::string::npos ? pointer : pointer.substr(slash + 1);
}

std::string study_key_unit(const std::string& pointer) {
  for (const KeySection& section : study_key_sections())
    for (const KeyDoc& row : section.rows) {
      const std::string path = (section.path == "/" ? std::string() : section.path) + "/" + row.key;
      if (path == pointer) return row.unit.empty() ? std::string("-") : row.unit;
    }
  return "-";
}

std::string case_name(const nlohmann::json& parameters, const nlohmann::json& labels) {
  if (!parameters.is_object() || parameters.empty()) return "all realisations";
  std::string out;
  for (const auto& [pointer, value] : parameters.items()) {
    std::string part;
    if (labels.is_object() && labels.contains(pointer) && labels[pointer].is_object())
      for (const auto& [text, label] : labels[pointer].items()) {  // by value: 0 and 0.0 are one number
        const nlohmann::json v = nlohmann::json::parse(text, nullptr, false);
        if (!v.is_discarded() && v == value && label.is_string()) part = label.get<std::string>();
      }
    if (part.empty())
      part = parameter_name(pointer) + " = " +
             (value.is_number()   ? format_text("%.6g", value.get<double>())
              : value.is_string() ? value.get<std::string>()
                                  : value.dump());
    out += (out.empty() ? "" : ", ") + part;
  }
  return out;
}

AxisUnit axis_unit(const std::string& si_unit, double max_abs) {
  if (si_unit != "Pa" || !std::isfinite(max_abs)) return {si_unit, 1.0};
  if (max_abs >= 1e9) return {"GPa", 1e9};
  if (max_abs >= 1e6) return {"MPa", 1e6};
  if (max_abs >= 1e3) return {"kPa", 1e3};
  return {"Pa", 1.0};
}

std::string case_colour(std::size_t rank) {
  // Ten colours a reader tells apart (the "tab10" cycle), then again darker.
  static const std::array<const char*, 10> colours = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                                      "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return std::string("rgb '") + colours[rank % colours.size()] + "'";
}

}  // namespace sdem
