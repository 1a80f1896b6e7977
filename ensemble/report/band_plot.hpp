#pragma once
/// `sdem plot`: a band plot (gnuplot, PNG) of a band set: per case one mean line and a shaded
/// band along the cumulative axial strain, its stages joined into one curve, labelled with the
/// case it came from (and how many of its realisations failed). gnuplot runs without a shell, on
/// files in a private temporary directory; the PNG is moved into place when it is complete.
#include "ensemble/stats/bands.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace sdem {

/// The PNG terminal of `sdem plot`; `sdem report` draws SVG (report.hpp).
inline constexpr const char* kPngTerminal = "pngcairo size 1000,650 noenhanced";

/// `labels`: the study's "labels" (case names, names.hpp).
void write_band_plot(const BandSet& bands, const std::string& out_png, const nlohmann::json& labels);
/// The gnuplot data (one block per case with results, its stages in order) and script.
std::string band_plot_data(const BandSet& bands);
/// Cases named by case_name, coloured by case_colour (their rank among bands.cases), stresses in
/// the unit axis_unit gives for the band's largest value.
std::string band_plot_script(const BandSet& bands, const std::string& data_path, const std::string& out_path,
                             const nlohmann::json& labels, const std::string& terminal = kPngTerminal);

/// One curve's data block: x, mean, lower, upper per line, its stages in order, each leg in its
/// direction of travel, lone points (n = 1 beside shared ones) left out.
std::string curve_data(const std::vector<const BandBlock*>& blocks);
/// The unit of a recorded quantity as the axis labels print it ("Pa", "N", "J", "-").
std::string quantity_unit(const std::string& quantity);

struct PlotText {
  std::string title, xlabel, ylabel;
  double yscale = 1.0;  ///< the data's values are drawn divided by it (axis_unit)
};
struct PlotSeries {
  std::string label;
  std::string colour = "1";  ///< gnuplot colour: an index, or "rgb '#1f77b4'" (case_colour)
};
/// A band plot of data blocks 0, 1, ... (curve_data joined by two blank lines), one series each:
/// shaded band and mean line.
std::string band_series_script(const PlotText& text, const std::vector<PlotSeries>& series, const std::string& data,
                               const std::string& out, const std::string& terminal);

/// Runs gnuplot on `data` with the script `script(data_path, out_path)` builds, in a private
/// temporary directory, without a shell; returns the bytes of the file it wrote (out_path ends
/// in `suffix`). RunFailure when gnuplot fails.
std::string run_gnuplot(const std::string& data,
                        const std::function<std::string(const std::string&, const std::string&)>& script,
                        const std::string& suffix);

}  // namespace sdem
