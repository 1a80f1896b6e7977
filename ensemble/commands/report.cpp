// sdem report: the whole study on one self-contained HTML page (ensemble/report/).
#include "ensemble/commands/command.hpp"

#include "ensemble/io/provenance.hpp"

#include "ensemble/report/report.hpp"

#include <cstdio>
#include <memory>

namespace sdem::cli {

void add_report_command(CLI::App& app, CommandContext&) {
  struct Options {
    ReportOptions report;
    std::string kind = "mean";
  };
  auto o = std::make_shared<Options>();
  auto* rp = app.add_subcommand("report",
                                "One self-contained HTML page of a database: study, provenance, summary, band plots "
                                "(SVG), case shares, delta/sigma histograms, paired comparisons");
  rp->add_option("--db", o->report.database, "Result database")->required();
  rp->add_option("--out", o->report.out, "HTML file to write")->required();
  rp->add_option("--quantity", o->report.quantities,
                 "Band plots of these recorded quantities only (repeat the option; default: every one recorded)");
  rp->add_option("--level", o->report.level, "Confidence level")->capture_default_str();
  rp->add_option("--kind", o->kind, "mean, prediction, simultaneous or conformal")->capture_default_str();
  rp->add_option("--threads", o->report.threads, "gnuplot processes at once (0 = all cores)")->capture_default_str();
  rp->callback([o] {
    check_output_path(o->report.out, "--out");
    o->report.threads = usable_threads(o->report.threads, "--threads", "sdem report");
    o->report.kind = parse_band_kind(o->kind);
    const ReportOutcome res = write_report(o->report);
    std::printf("report: %s (%d plots, %d tables)\n", o->report.out.c_str(), res.plots, res.tables);
  });
}

}  // namespace sdem::cli
