// sdem equivalence: two one-sided tests of faster settings against a baseline
// (ensemble/analysis/equivalence.hpp).
#include "ensemble/commands/command.hpp"

#include "ensemble/analysis/equivalence.hpp"

#include <iostream>
#include <memory>

namespace sdem::cli {

void add_equivalence_command(CLI::App& app, CommandContext&) {
  auto o = std::make_shared<EquivalenceOptions>();
  auto* eq = app.add_subcommand("equivalence",
                                "Whether settings give the baseline's answers: two one-sided tests on the paired "
                                "differences of preparation and loading quantities");
  eq->add_option("--db", o->db, "Result database")->required();
  eq->add_option("--against", o->against,
                 "Another database of the same study (another build): each case against the same case there");
  eq->add_option("--baseline", o->baseline, "The baseline case (without --against)")->capture_default_str();
  eq->add_option("--case", o->cases, "The settings in the order of the sequence (default: the other cases by index)");
  eq->add_option("--alpha", o->alpha, "Level of each one-sided test")->capture_default_str();
  eq->add_option("--margin", o->margin, "Margin as a fraction of the baseline's replicate sd")->capture_default_str();
  eq->add_option("--strain", o->strains, "Axial strains at which the stresses are compared (default 0.05 0.1 0.2)");
  eq->add_option("--format", o->format, "table or json")->capture_default_str();
  eq->callback([o] { write_equivalence(*o, std::cout); });
}

}  // namespace sdem::cli
