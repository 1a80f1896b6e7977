#include "ensemble/stats/equivalence.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"

#include <algorithm>
#include <cmath>

namespace sdem {

EquivalenceCheck equivalence_check(const std::string& quantity, double x, bool log, const ReplicateValues& baseline,
                                   const ReplicateValues& setting, double alpha, double margin_fraction,
                                   double resolution) {
  if (!(alpha > 0.0 && alpha < 0.5)) throw InputError("--alpha: must be in (0, 0.5) (got " + to_text(alpha) + ")");
  if (!(margin_fraction > 0.0))
    throw InputError("--margin: must be > 0, a fraction of the baseline's sd (got " + to_text(margin_fraction) + ")");
  EquivalenceCheck c;
  c.quantity = quantity;
  c.x = x;
  c.log = log;
  auto scale = [log](double v) { return log ? (v > 0.0 ? std::log(v) : kUndefined) : v; };
  std::vector<double> base, diff;
  for (const auto& [r, v] : baseline) base.push_back(scale(v));
  for (const auto& [r, v] : setting)
    if (const auto b = baseline.find(r); b != baseline.end()) diff.push_back(scale(v) - scale(b->second));
  for (const std::vector<double>* values : {&base, &diff})
    for (double v : *values)
      if (!std::isfinite(v)) return c;  // a non-positive value on a log scale: not equivalent
  const SampleStats b = sample_stats(base);
  c.baseline_sd = b.sd;
  c.resolution = std::isfinite(resolution) && resolution > 0.0 ? resolution : 0.0;
  c.margin = std::max(margin_fraction * b.sd, c.resolution);
  c.n = diff.size();
  if (diff.size() < 2 || !std::isfinite(b.sd)) return c;
  if (c.margin == 0.0) {  // every baseline replicate the same, and no resolution: equivalent only when equal
    c.mean_difference = c.lower = c.upper = 0.0;
    for (double v : diff) c.equivalent = c.equivalent || v != 0.0;
    c.equivalent = !c.equivalent;
    if (!c.equivalent) c.mean_difference = c.lower = c.upper = kUndefined;
    return c;
  }
  // TOST at alpha: both one-sided tests reject exactly when the (1 - 2 alpha) interval of the
  // mean difference lies inside (-margin, margin).
  const SampleStats d = sample_stats(diff, 1.0 - 2.0 * alpha);
  c.mean_difference = d.mean;
  c.lower = d.lower;
  c.upper = d.upper;
  c.equivalent = d.lower > -c.margin && d.upper < c.margin;
  return c;
}

int apply_fixed_sequence(std::vector<SettingVerdict>& settings) {
  int last = -1;
  bool open = true;
  for (std::size_t i = 0; i < settings.size(); ++i) {
    SettingVerdict& s = settings[i];
    s.tested = open;
    s.equivalent = open && !s.checks.empty();
    for (const EquivalenceCheck& c : s.checks) s.equivalent = s.equivalent && c.equivalent;
    if (s.equivalent)
      last = static_cast<int>(i);
    else
      open = false;
  }
  return last;
}

nlohmann::json equivalence_json(const std::vector<SettingVerdict>& settings, const std::string& baseline_label,
                                double alpha, double margin_fraction) {
  nlohmann::json doc = {{"baseline", baseline_label},
                        {"alpha", alpha},
                        {"margin_fraction", margin_fraction},
                        {"settings", nlohmann::json::array()}};
  for (const SettingVerdict& s : settings) {
    nlohmann::json js = {{"case", s.case_index},
                         {"setting", s.label},
                         {"tested", s.tested},
                         {"equivalent", s.equivalent},
                         {"checks", nlohmann::json::array()}};
    for (const EquivalenceCheck& c : s.checks)
      js["checks"].push_back({{"quantity", c.quantity},
                              {"x", c.x},
                              {"log", c.log},
                              {"n", c.n},
                              {"mean_difference", json_number(c.mean_difference)},
                              {"lower", json_number(c.lower)},
                              {"upper", json_number(c.upper)},
                              {"baseline_sd", json_number(c.baseline_sd)},
                              {"resolution", c.resolution},
                              {"margin", json_number(c.margin)},
                              {"equivalent", c.equivalent}});
    doc["settings"].push_back(js);
  }
  return doc;
}

void write_equivalence(const std::vector<SettingVerdict>& settings, const std::string& baseline_label, double alpha,
                       double margin_fraction, const std::string& format, std::ostream& out) {
  if (format == "json") {
    out << equivalence_json(settings, baseline_label, alpha, margin_fraction).dump(2) << '\n';
    return;
  }
  if (format != "table") throw InputError("--format: must be table or json (got " + format + ")");
  out << "baseline: " << baseline_label << '\n'
      << format_text(
             "two one-sided tests at alpha = %g; margin %g x the baseline's replicate sd; settings in a "
             "fixed sequence\n",
             alpha, margin_fraction);
  for (const SettingVerdict& s : settings) {
    out << "setting case " << s.case_index << ' ' << s.label << ": "
        << (!s.tested      ? "not tested (an earlier setting in the sequence is not equivalent)"
            : s.equivalent ? "EQUIVALENT"
                           : "not shown equivalent")
        << '\n';
    if (!s.tested) continue;
    out << format_text("  %-24s %6s %4s %12s %27s %11s %s\n", "quantity", "x", "n", "mean diff",
                       format_text("%g %% interval", 100.0 * (1.0 - 2.0 * alpha)).c_str(), "margin", "");
    for (const EquivalenceCheck& c : s.checks)
      out << format_text("  %-24s %6.3g %4zu %12.4g [%12.4g, %12.4g] %11.4g %s\n",
                         (c.log ? "ln " + c.quantity : c.quantity).c_str(), c.x, c.n, c.mean_difference, c.lower,
                         c.upper, c.margin, c.equivalent ? "ok" : "NOT");
  }
}

}  // namespace sdem
