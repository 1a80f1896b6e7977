#pragma once
/// `sdem plot`: a band plot (gnuplot, PNG) of a band set: per case one mean line and a shaded
/// band along the cumulative axial strain, its stages joined into one curve, labelled with the
/// case it came from (and how many of its realisations failed). gnuplot runs without a shell, on
/// files in a private temporary directory; the PNG is moved into place when it is complete.
#include "ensemble/stats/bands.hpp"

#include <string>

namespace sdem {

void write_band_plot(const BandSet& bands, const std::string& out_png);
/// The gnuplot data (one block per case with results, its stages in order) and script.
std::string band_plot_data(const BandSet& bands);
std::string band_plot_script(const BandSet& bands, const std::string& data_path, const std::string& png_path);

}  // namespace sdem
