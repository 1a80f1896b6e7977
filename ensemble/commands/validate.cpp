// sdem validate: every problem of a study file at once, each with its JSON pointer.
#include "ensemble/commands/command.hpp"

#include "ensemble/study/reader.hpp"

#include <cstdio>
#include <memory>

namespace sdem::cli {

void add_validate_command(CLI::App& app, CommandContext&) {
  auto path = std::make_shared<std::string>();
  auto* v = app.add_subcommand("validate", "Check a study file (every error at once) without running it");
  v->add_option("STUDY", *path, "Study JSON file")->required();
  v->callback([path] {
    std::vector<StudyCase> cases;
    const StudySpec spec = read_study_file(*path, &cases);
    if (spec.stopping)
      std::printf("%s: ok, %zu case(s) x %d to %d realisation(s) (stopping rule on %s), %zu stage(s)\n", path->c_str(),
                  cases.size(), spec.realisations, spec.stopping->max_realisations, spec.stopping->quantity.c_str(),
                  spec.stages.size());
    else
      std::printf("%s: ok, %zu case(s) x %d realisation(s), %zu stage(s)\n", path->c_str(), cases.size(),
                  spec.realisations, spec.stages.size());
  });
}

}  // namespace sdem::cli
