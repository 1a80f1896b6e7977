// sdem merge: the shard databases of one study combined into one, never duplicating
// (ensemble/store/merge.hpp).
#include "ensemble/commands/command.hpp"

#include "ensemble/analysis/analysis.hpp"
#include "ensemble/io/provenance.hpp"
#include "ensemble/store/inspect.hpp"
#include "ensemble/store/merge.hpp"

#include <cstdio>
#include <memory>
#include <vector>

namespace sdem::cli {

void add_merge_command(CLI::App& app, CommandContext& ctx) {
  struct Options {
    std::string out;
    std::vector<std::string> in;
  };
  auto o = std::make_shared<Options>();
  auto* mg = app.add_subcommand("merge", "Combine shard databases of one study (never duplicating)");
  mg->add_option("OUT", o->out, "Output database (created, or extended if it holds the same study)")->required();
  mg->add_option("IN", o->in, "Shard databases")->required();
  mg->callback([o, &ctx] {
    const MergeOutcome m = merge_databases(o->out, o->in, command_line(ctx.argc, ctx.argv));
    std::printf("%s: %d realisation(s) added, %d already there\n", o->out.c_str(), m.added, m.duplicates);
    // What the merged database still lacks (a shard not merged, an interrupted shard).
    auto db = open_results(o->out);
    DatabaseScope scope;
    const auto cases = case_status(*db, &scope);
    for (const std::string& w : completeness_warnings(cases, scope))
      std::fprintf(stderr, "sdem merge: warning: %s\n", w.c_str());
  });
}

}  // namespace sdem::cli
