// sdem plot: a band plot of a recorded quantity (gnuplot PNG), the mean line and shaded band of
// each case, its stages as one curve.
#include "ensemble/commands/command.hpp"

#include "ensemble/analysis/analysis.hpp"
#include "ensemble/report/band_plot.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace sdem::cli {

void add_plot_command(CLI::App& app, CommandContext&) {
  struct Options {
    std::string db, quantity, out, kind = "mean";
    double level = 0.95;
  };
  auto o = std::make_shared<Options>();
  auto* pl = app.add_subcommand(
      "plot", "Band plot of a quantity along axial strain (gnuplot PNG): mean line and shaded band per case");
  pl->add_option("--db", o->db, "Result database")->required();
  pl->add_option("--quantity", o->quantity, "Quantity")->required();
  pl->add_option("--out", o->out, "Output PNG")->required();
  pl->add_option("--level", o->level, "Confidence level")->capture_default_str();
  pl->add_option("--kind", o->kind, "mean, prediction, simultaneous or conformal")->capture_default_str();
  pl->callback([o] {
    check_output_path(o->out, "--out");
    const BandSet bands = compute_bands(o->db, o->quantity, o->level, parse_band_kind(o->kind));
    for (const std::string& w : band_warnings(bands)) std::cerr << "sdem: warning: " << w << '\n';
    write_band_plot(bands, o->out, study_labels(o->db));
    std::printf("plot: %s\n", o->out.c_str());
  });
}

}  // namespace sdem::cli
