#include "ensemble/report/band_plot.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/process.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/stats/stats.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "ensemble/quantities/quantities.hpp"
#include "ensemble/report/names.hpp"

namespace sdem {

std::string quantity_unit(const std::string& q) {
  if (const RecordQuantity* r = find_record_quantity(q)) return r->unit;
  if (const ScalarQuantity* s = find_scalar_quantity(q)) return s->unit;
  return "-";
}

std::string curve_data(const std::vector<const BandBlock*>& blocks) {
  std::ostringstream d;
  d.precision(10);
  // One curve through the stages, each leg in its direction of travel: a leg that lies below
  // where the curve stands unloads and is drawn from its highest x down. Lone points (n = 1 in a
  // block with a band: where a stress-ended leg stopped, one realisation each) are left out of
  // the mean line.
  double at = -std::numeric_limits<double>::infinity();
  for (const BandBlock* b : blocks) {
    const bool shared = std::any_of(b->points.begin(), b->points.end(), [](const BandPoint& p) { return p.n >= 2; });
    std::vector<const BandPoint*> leg;
    for (const BandPoint& p : b->points)
      if (p.n >= 2 || !shared) leg.push_back(&p);
    if (leg.empty()) continue;
    if (leg.size() > 1 && leg.back()->x <= at + 1e-12) std::reverse(leg.begin(), leg.end());
    for (const BandPoint* p : leg) {
      d << p->x << ' ' << p->mean << ' ';
      if (std::isnan(p->lower))
        d << "NaN NaN\n";
      else
        d << p->lower << ' ' << p->upper << '\n';
    }
    at = leg.back()->x;
  }
  return d.str();
}

std::string band_plot_data(const BandSet& bands) {
  std::map<int, std::vector<const BandBlock*>> by_case;
  for (const BandBlock& b : bands.blocks) by_case[b.case_index].push_back(&b);
  std::string d;
  for (const auto& [c, blocks] : by_case) {
    if (!d.empty()) d += "\n\n";
    d += curve_data(blocks);
  }
  return d;
}

std::string band_series_script(const PlotText& text, const std::vector<PlotSeries>& series, const std::string& data,
                               const std::string& out, const std::string& terminal) {
  std::ostringstream g;
  g << "set terminal " << terminal << "\nset output " << gnuplot_quote(out) << "\nset grid\n"
    << "set key top left box opaque\nset datafile missing 'NaN'\n"
    << "set xlabel " << gnuplot_quote(text.xlabel) << "\nset ylabel " << gnuplot_quote(text.ylabel) << "\nset title "
    << gnuplot_quote(text.title) << "\nset style fill transparent solid 0.25 noborder\n";
  if (series.empty()) {
    g << "set label 1 'no results' at graph 0.5, 0.5 center\nplot [0:1] [0:1] NaN notitle\n";
    return g.str();
  }
  g << "plot ";
  const std::string k = format_text("%.17g", text.yscale);
  // Every band first, then every mean line over them: no band tints another case's line.
  for (std::size_t i = 0; i < series.size(); ++i)
    g << (i ? ", " : "") << gnuplot_quote(data) << " index " << i << " using 1:($3/" << k << "):($4/" << k
      << ") with filledcurves lc " << series[i].colour << " notitle";
  for (std::size_t i = 0; i < series.size(); ++i)
    g << ", '' index " << i << " using 1:($2/" << k << ") with lines lw 2 lc " << series[i].colour << " title "
      << gnuplot_quote(series[i].label);
  g << "\n";
  return g.str();
}

std::string band_plot_script(const BandSet& bands, const std::string& data, const std::string& out,
                             const nlohmann::json& labels, const std::string& terminal) {
  std::map<int, std::vector<const BandBlock*>> by_case;
  double largest = 0.0;
  for (const BandBlock& b : bands.blocks) {
    by_case[b.case_index].push_back(&b);
    for (const BandPoint& p : b.points)
      for (const double v : {p.mean, p.lower, p.upper})
        if (std::isfinite(v)) largest = std::max(largest, std::abs(v));
  }
  const AxisUnit unit = axis_unit(quantity_unit(bands.quantity), largest);
  PlotText text;
  text.xlabel = "axial strain since the first loading stage [-]";
  text.ylabel = bands.quantity + " [" + unit.unit + "]";
  text.yscale = unit.scale;
  text.title = bands.quantity + ": mean and " + std::to_string(static_cast<int>(bands.level * 100 + 0.5)) + " % " +
               to_string(bands.kind) + " band per case";
  std::map<int, std::size_t> rank;  // a case's colour: its place among the database's cases
  for (const auto& [c, info] : bands.cases) rank.emplace(c, rank.size());
  std::vector<PlotSeries> series;  // the cases that have results, in order (the data blocks)
  for (const auto& [c, blocks] : by_case) {
    const auto info = bands.cases.find(c);
    std::string label = "case " + std::to_string(c);
    if (info != bands.cases.end()) {
      label = case_name(nlohmann::json::parse(info->second.parameters), labels);
      if (info->second.failed > 0)
        label += " (" + std::to_string(info->second.failed) + " of " +
                 std::to_string(info->second.done + info->second.failed) + " failed)";
    }
    series.push_back({label, case_colour(rank.count(c) ? rank.at(c) : static_cast<std::size_t>(c))});
  }
  return band_series_script(text, series, data, out, terminal);
}

std::string run_gnuplot(const std::string& data,
                        const std::function<std::string(const std::string&, const std::string&)>& script,
                        const std::string& suffix) {
  std::string pattern = (std::filesystem::temp_directory_path() / "sdem-plot-XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw RunFailure("plot: cannot create a temporary directory");
  const std::filesystem::path dir = pattern;
  struct Cleanup {
    std::filesystem::path dir;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  } cleanup{dir};
  const auto data_path = dir / "plot.dat", script_path = dir / "plot.gp", out = dir / ("plot" + suffix);
  std::ofstream(data_path) << data;
  std::ofstream(script_path) << script(data_path.string(), out.string());
  // gnuplot's notes ("empty y range" for a constant curve) are not the user's concern; its
  // messages are shown when it fails.
  const auto messages = dir / "gnuplot.err";
  if (run_program({"gnuplot", script_path.string()}, messages.string()) != 0 || !std::filesystem::exists(out)) {
    std::ifstream err(messages);
    std::ostringstream why;
    why << err.rdbuf();
    throw RunFailure("gnuplot failed (scripts/install-deps installs gnuplot-nox)" +
                     (why.str().empty() ? std::string() : ": " + why.str()));
  }
  std::ifstream in(out, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_band_plot(const BandSet& bands, const std::string& out_png, const nlohmann::json& labels) {
  const std::string png = run_gnuplot(
      band_plot_data(bands),
      [&](const std::string& data, const std::string& out) { return band_plot_script(bands, data, out, labels); },
      ".png");
  write_file_whole(out_png, png);
}

}  // namespace sdem
