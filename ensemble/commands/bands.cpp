// sdem bands: the confidence bands of a recorded quantity along the strain grid, per case and
// stage, as CSV or JSON (ensemble/stats/bands.hpp).
#include "ensemble/commands/command.hpp"

#include "ensemble/analysis/analysis.hpp"

#include <iostream>
#include <memory>
#include <optional>

namespace sdem::cli {

void add_bands_command(CLI::App& app, CommandContext&) {
  struct Options {
    std::string db, quantity, kind = "mean", format = "csv";
    double level = 0.95;
    int stage = -1;
  };
  auto o = std::make_shared<Options>();
  auto* bd = app.add_subcommand("bands",
                                "Confidence bands of a quantity along axial strain, per case and stage "
                                "(CSV: case,stage,x,n,mean,sd,lower,upper,clipped; docs/STATISTICS.md)");
  bd->add_option("--db", o->db, "Result database")->required();
  bd->add_option("--quantity", o->quantity, "Quantity, e.g. porosity, mean_stress, case_III_share")->required();
  bd->add_option("--level", o->level, "Confidence level")->capture_default_str();
  bd->add_option("--kind", o->kind,
                 "mean (t-interval of the mean), prediction (a new specimen, point by point), simultaneous "
                 "(covers the whole mean curve of a stage: Euler-characteristic or Bonferroni t), conformal (a new "
                 "specimen's whole curve, distribution-free: split conformal, needs 1/alpha - 1 calibration curves)")
      ->capture_default_str();
  bd->add_option("--format", o->format, "csv or json")->capture_default_str();
  auto* stage = bd->add_option("--stage", o->stage, "Only this stage (index in the study's stages, 0 = isotropic)");
  bd->callback([o, stage] {
    if (o->format != "csv" && o->format != "json")
      throw InputError("--format: must be csv or json (got " + o->format + ")");
    const auto only = stage->count() ? std::optional<int>(o->stage) : std::nullopt;
    const BandSet bands = compute_bands(o->db, o->quantity, o->level, parse_band_kind(o->kind), only);
    write_bands(bands, o->format, std::cout, std::cerr);
  });
}

}  // namespace sdem::cli
