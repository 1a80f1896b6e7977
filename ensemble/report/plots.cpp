#include "ensemble/report/plots.hpp"

#include "ensemble/io/process.hpp"
#include "ensemble/report/band_plot.hpp"
#include "ensemble/report/names.hpp"
#include "ensemble/report/report.hpp"
#include "ensemble/report/trends.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <sstream>

namespace sdem {
namespace {

constexpr const char* kSvgTerminal = "svg size 900,540 dynamic noenhanced font 'sans,12' background '#ffffff'";

// Per plotted quantity: the mean and band of every case, overlaid.
void add_band_plots(const ReportData& d, ReportPlots& p) {
  std::vector<PlotJob>& jobs = p.jobs;
  for (const std::string& q : d.plotted) {
    const BandSet& bands = d.bands.at(q);
    PlotJob j;
    j.anchor = "band-" + q;
    j.quantity = q;
    j.title = q + ": mean and " + d.band_name + " per case";
    j.caption = q + " [" + quantity_unit(q) +
                "] along the axial strain since the first loading stage; per case the mean " + "line and its " +
                d.band_name + " (docs/STATISTICS.md).";
    j.data = band_plot_data(bands);
    j.script = [b = &bands, l = &d.labels](const std::string& data, const std::string& out) {  // d outlives the jobs
      return band_plot_script(*b, data, out, *l, kSvgTerminal);
    };
    p.band_job[q] = jobs.size();
    jobs.push_back(std::move(j));
  }
}

// Per case: the shares of its contacts in the law's cases I, II and III.
void add_share_plots(const ReportData& d, ReportPlots& p) {
  if (!d.have_shares) return;
  std::vector<PlotJob>& jobs = p.jobs;
  std::vector<const BandSet*> sets;
  for (const std::string& q : case_share_quantities()) sets.push_back(&d.bands.at(q));
  for (const auto& [c, info] : d.cases) {
    std::string data;
    std::vector<PlotSeries> series;
    for (std::size_t k = 0; k < case_share_quantities().size(); ++k) {
      std::vector<const BandBlock*> blocks;
      for (const BandBlock& b : sets[k]->blocks)
        if (b.case_index == c) blocks.push_back(&b);
      if (blocks.empty()) continue;
      if (!data.empty()) data += "\n\n";
      data += curve_data(blocks);
      series.push_back({std::string("case ") + (k == 0 ? "I" : k == 1 ? "II" : "III"), std::to_string(k + 1)});
    }
    if (series.empty()) continue;
    PlotJob j;
    j.anchor = "shares-case-" + std::to_string(c);
    const std::string name = case_name(nlohmann::json::parse(info.parameters), d.labels);
    j.title = name + ": share of the contacts in the law's cases";
    j.caption = "Case " + std::to_string(c) + " (" + name + ")" +
                ": the share of the pairs within reach in case I, II and III of the rough law (docs/PHYSICS.md), " +
                "mean and " + d.band_name + ".";
    j.data = data;
    PlotText text{j.title, "axial strain since the first loading stage [-]", "share of the contacts [-]"};
    j.script = [text, series](const std::string& d, const std::string& out) {
      return band_series_script(text, series, d, out, kSvgTerminal);
    };
    p.share_jobs.push_back(jobs.size());
    jobs.push_back(std::move(j));
  }
}

// delta/sigma histograms at each realisation's first and last record, summed over replicates.
void add_histogram_plots(const ReportData& d, ReportPlots& p) {
  std::vector<PlotJob>& jobs = p.jobs;
  for (const bool last : {false, true}) {
    const auto& per_case = d.histograms[last ? 1 : 0];  // case -> (bin centre, count)
    if (per_case.empty()) continue;
    std::ostringstream text;
    text.precision(10);
    std::vector<std::pair<std::string, std::string>> series;
    std::map<int, std::size_t> rank;  // the case's colour, as in every figure
    for (const auto& [c, info] : d.cases) rank.emplace(c, rank.size());
    for (const auto& [c, bins] : per_case) {
      double total = 0.0;
      for (const auto& b : bins) total += b.second;
      if (total <= 0.0) continue;  // smooth spheres (sigma = 0): no delta / sigma
      if (!series.empty()) text << "\n\n";
      for (const auto& [x, count] : bins) text << x << ' ' << (total > 0 ? count / total : 0.0) << '\n';
      const auto info = d.cases.find(c);
      series.emplace_back(info != d.cases.end() ? case_name(nlohmann::json::parse(info->second.parameters), d.labels)
                                                : "case " + std::to_string(c),
                          case_colour(rank.count(c) ? rank.at(c) : static_cast<std::size_t>(c)));
    }
    if (series.empty()) continue;
    PlotJob j;
    j.anchor = last ? "histogram-end" : "histogram-start";
    j.title = std::string("delta / sigma of the pairs within reach, ") +
              (last ? "at each realisation's last record" : "at each realisation's first record");
    j.caption = std::string("The distribution of delta / sigma (overlap over the pair's roughness; negative: a gap) ") +
                (last ? "at the last record" : "at the first record (the end of the preparation)") +
                " of every realisation, each case's replicates together, as a share of its pairs; cases of smooth "
                "spheres (sigma = 0) have none.";
    j.data = text.str();
    j.script = [series, title = j.title](const std::string& data, const std::string& out) {
      std::ostringstream g;
      g << "set terminal " << kSvgTerminal << "\nset output " << gnuplot_quote(out)
        << "\nset grid\nset key top left box opaque\nset xlabel 'delta / sigma [-]'\nset ylabel 'share of the pairs "
           "[-]'\nset title "
        << gnuplot_quote(title) << "\nplot ";
      for (std::size_t i = 0; i < series.size(); ++i)
        g << (i ? ", " : "") << gnuplot_quote(data) << " index " << i << " using 1:2 with histeps lw 2 lc "
          << series[i].second << " title " << gnuplot_quote(series[i].first);
      g << "\n";
      return g.str();
    };
    p.histogram_jobs.push_back(jobs.size());
    jobs.push_back(std::move(j));
  }
}

}  // namespace

ReportPlots draw_report_plots(const ReportData& d) {
  ReportPlots p;
  add_band_plots(d, p);
  add_share_plots(d, p);
  add_histogram_plots(d, p);
  add_trend_plots(d, p);
  std::vector<PlotJob>& jobs = p.jobs;
  {
    tbb::task_arena arena(d.options.threads > 0 ? d.options.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t i) {
        PlotJob& j = jobs[i];
        std::string prefix = "p";  // appended, not "p" + ...: GCC 12's -Wstringop-overflow false positive
        prefix += std::to_string(i);
        prefix += '_';
        j.svg = inline_svg(run_gnuplot(j.data, j.script, ".svg"), prefix, j.title);
      });
    });
  }
  return p;
}

}  // namespace sdem
