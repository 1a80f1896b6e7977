#include "ensemble/stats/plot.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/process.hpp"
#include "ensemble/stats/stats.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace sdem {
namespace {

std::string unit_of(const std::string& q) {
  if (q.find("stress") != std::string::npos) return "Pa";
  if (q.find("force") != std::string::npos) return "N";
  if (q == "kinetic_energy") return "J";
  return "-";
}

}  // namespace

std::string band_plot_data(const BandSet& bands) {
  std::map<int, std::vector<const BandBlock*>> by_case;
  for (const BandBlock& b : bands.blocks) by_case[b.case_index].push_back(&b);
  std::ostringstream d;
  d.precision(10);
  bool first = true;
  for (const auto& [c, blocks] : by_case) {
    if (!first) d << "\n\n";
    first = false;
    // One curve per case through its stages, each leg in its direction of travel: a leg that
    // lies below where the curve stands unloads and is drawn from its highest x down. Lone points
    // (n = 1 in a block with a band: where a stress-ended leg stopped, one realisation each) are
    // left out of the mean line.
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
  }
  return d.str();
}

std::string band_plot_script(const BandSet& bands, const std::string& data, const std::string& png) {
  std::map<int, std::vector<const BandBlock*>> by_case;
  for (const BandBlock& b : bands.blocks) by_case[b.case_index].push_back(&b);
  std::ostringstream g;
  g << "set terminal pngcairo size 1000,650 noenhanced\nset output " << gnuplot_quote(png) << "\nset grid\n"
    << "set key top left box opaque\nset datafile missing 'NaN'\n"
    << "set xlabel 'axial strain since the first loading stage [-]'\nset ylabel "
    << gnuplot_quote(bands.quantity + " [" + unit_of(bands.quantity) + "]") << "\nset title "
    << gnuplot_quote(bands.quantity + ": mean and " + std::to_string(static_cast<int>(bands.level * 100 + 0.5)) +
                     " % " + to_string(bands.kind) + " band per case")
    << "\nset style fill transparent solid 0.25 noborder\n";
  if (by_case.empty()) {
    g << "set label 1 'no results' at graph 0.5, 0.5 center\nplot [0:1] [0:1] NaN notitle\n";
    return g.str();
  }
  g << "plot ";
  int index = 0;  // data block index: the cases that have results, in order
  for (const auto& [c, blocks] : by_case) {
    const auto info = bands.cases.find(c);
    std::string label = "case " + std::to_string(c);
    if (info != bands.cases.end()) {
      label += " " + info->second.parameters;
      if (info->second.failed > 0)
        label += " (" + std::to_string(info->second.failed) + " of " +
                 std::to_string(info->second.done + info->second.failed) + " failed)";
    }
    g << (index ? ", " : "") << gnuplot_quote(data) << " index " << index << " using 1:3:4 with filledcurves lc "
      << c + 1 << " notitle, '' index " << index << " using 1:2 with lines lw 2 lc " << c + 1 << " title "
      << gnuplot_quote(label);
    ++index;
  }
  g << "\n";
  return g.str();
}

void write_band_plot(const BandSet& bands, const std::string& out_png) {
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
  const auto data = dir / "bands.dat", script = dir / "plot.gp", png = dir / "plot.png";
  std::ofstream(data) << band_plot_data(bands);
  std::ofstream(script) << band_plot_script(bands, data.string(), png.string());
  if (run_program({"gnuplot", script.string()}) != 0 || !std::filesystem::exists(png))
    throw RunFailure("gnuplot failed (scripts/install-deps installs gnuplot-nox)");
  std::filesystem::copy_file(png, out_png + ".part", std::filesystem::copy_options::overwrite_existing);
  std::filesystem::rename(out_png + ".part", out_png);
}

}  // namespace sdem
