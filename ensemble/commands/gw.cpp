#include "ensemble/commands/gw.hpp"

#include "ensemble/commands/command.hpp"

#include "ensemble/io/provenance.hpp"

#include "ensemble/io/text.hpp"

#include "engine/core/error.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sdem {

namespace {

gw::Model parse_model(const std::string& m) {
  if (m == "modified") return gw::Model::modified;
  if (m == "classic") return gw::Model::classic;
  throw InputError("--model: must be modified or classic (got " + m + ")");
}

const char* case_of_alpha_prime(double alpha_prime) {
  return alpha_prime > 1.0 ? "case I" : (alpha_prime > 0.0 ? "case II" : "case III");
}

}  // namespace

void write_gw(const GwOptions& o, std::ostream& out) {
  if (!(o.mu > 0.0 && o.mu <= gw::kMaxMu)) throw InputError("--mu: must be in (0, 1e12] (got " + to_text(o.mu) + ")");
  if (!(o.alpha_prime >= -3.0 && o.alpha_prime <= gw::kMaxAlphaPrime))
    throw InputError("--alpha-prime: must be in [-3, 1e12]; eq. 43 acts from a gap of 3 sigma (got " +
                     to_text(o.alpha_prime) + ")");
  if (o.cells < 8 || o.cells > 4096)
    throw InputError("--cells: must be in [8, 4096] (got " + std::to_string(o.cells) + ")");
  if (!(o.extent >= 4.0 && o.extent <= gw::kMaxExtent))
    throw InputError("--extent: must be in [4, 1e6] sigma (got " + to_text(o.extent) + ")");
  gw::SolverOptions so;
  so.cells = o.cells;
  so.extent = o.extent;
  so.estimate_grid_error = true;
  const gw::Model model = parse_model(o.model);
  const gw::Solution s = gw::solve(model, o.mu, o.alpha_prime, so);
  const bool modified = model == gw::Model::modified;

  if (o.profile && !o.json) {
    const gw::Profile p = gw::profile(s);
    out << (modified ? "r_star,p_star,p_hertz,p_rough,w_star,w_hertz,w_rough,gap\n" : "r_star,p_star,w_star,gap\n");
    for (std::size_t i = 0; i < p.radius.size(); ++i) {
      const double pt = p.pressure_hertz[i] + p.pressure_rough[i],
                   wt = p.displacement_hertz[i] + p.displacement_rough[i];
      if (modified)
        out << format_text("%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", p.radius[i], pt, p.pressure_hertz[i],
                           p.pressure_rough[i], wt, p.displacement_hertz[i], p.displacement_rough[i], p.gap[i]);
      else
        out << format_text("%.10g,%.10g,%.10g,%.10g\n", p.radius[i], pt, wt, p.gap[i]);
    }
    return;
  }
  const char* norm = s.normalisation == gw::Normalisation::delta ? "delta" : "sigma";
  if (o.json) {
    nlohmann::json j = {{"model", std::string(gw::to_string(model))},
                        {"mu", s.mu},
                        {"alpha_prime", s.alpha_prime},
                        {"case", case_of_alpha_prime(s.alpha_prime)},
                        {"p_star", s.p_star},
                        {"normalisation", norm},
                        {"force_over_hertz_sigma", s.force_sigma},
                        {"rough_force_over_hertz_sigma", s.rough_force_sigma},
                        {"iterations", s.iterations},
                        {"residual", s.residual},
                        {"grid_error", s.grid_error},
                        {"cells", o.cells},
                        {"extent", o.extent}};
    if (o.profile) {
      const gw::Profile p = gw::profile(s);
      j["profile"] = {{"r_star", p.radius},
                      {"p_hertz", p.pressure_hertz},
                      {"p_rough", p.pressure_rough},
                      {"w_hertz", p.displacement_hertz},
                      {"w_rough", p.displacement_rough},
                      {"gap", p.gap}};
    }
    out << j.dump() << '\n';
    return;
  }
  out << format_text(
      "%s Greenwood-Williamson model, mu %g, alpha' %g (%s): P* = %.8g, normalised by P_H(%s)\n"
      "  P / P_H(sigma) = %.8g, of which the summits carry %.8g\n"
      "  Newton iterations %d, residual %.2g sigma; %d annuli, grid error estimate %.2g\n",
      std::string(gw::to_string(model)).c_str(), s.mu, s.alpha_prime, case_of_alpha_prime(s.alpha_prime), s.p_star,
      norm, s.force_sigma, s.rough_force_sigma, s.iterations, s.residual, o.cells, s.grid_error);
}

std::string gw_table_command(const GwTableOptions& o) {
  std::ostringstream c;
  c.precision(10);
  c << "sdem gw-table";
  if (o.grid.mu_list.empty()) {
    c << " --mu-min " << o.grid.mu_min << " --mu-max " << o.grid.mu_max << " --mu-points " << o.grid.mu_points;
  } else {
    c << " --mu ";
    for (std::size_t i = 0; i < o.grid.mu_list.size(); ++i) c << (i ? "," : "") << o.grid.mu_list[i];
  }
  c << " --points " << o.grid.points << " --case1-points " << o.grid.case1_points << " --cells " << o.cells << " --out "
    << o.out;
  return c.str();
}

void write_gw_table(const GwTableOptions& o) {
  if (o.out.empty()) throw InputError("--out: give the file to write");
  gw::SolverOptions so;
  so.cells = o.cells;
  const auto t0 = std::chrono::steady_clock::now();
  const gw::Table table = gw::Table::compute(o.grid, so, gw_table_command(o), o.threads, [&](int done, int total) {
    if (!o.quiet) std::fprintf(stderr, "\rsdem gw-table: mu node %d of %d", done, total);
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string part = o.out + ".part";
  {
    std::ofstream f(part, std::ios::binary);
    if (!f) throw InputError("--out: cannot write " + part);
    f << table.text();
    if (!f.flush()) {
      f.close();
      std::filesystem::remove(part);
      throw RunFailure("writing " + part + " failed (disk full?); nothing was written to " + o.out);
    }
  }
  std::filesystem::rename(part, o.out);
  if (!o.quiet)
    std::fprintf(stderr, "\nsdem gw-table: %zu mu x %d alpha' nodes in %.2f s; wrote %s\n", table.mu_nodes().size(),
                 table.nodes(), seconds, o.out.c_str());
}

}  // namespace sdem

namespace sdem::cli {

void add_gw_commands(CLI::App& app, CommandContext&) {
  auto gwo = std::make_shared<GwOptions>();
  auto* g = app.add_subcommand("gw",
                               "Solve the Greenwood-Williamson rough-sphere model once: P* (eq. 43 "
                               "normalisation), or the pressure and deformation profile");
  g->add_option("--model", gwo->model, "modified (eqs. 21-35) or classic (eqs. 13-17)")->capture_default_str();
  g->add_option("--mu", gwo->mu, "Roughness parameter mu of eq. 18, > 0 [-]")->required();
  g->add_option("--alpha-prime", gwo->alpha_prime, "delta / sigma (eq. 19), >= -3 [-]")->required();
  g->add_flag("--profile", gwo->profile, "CSV of r*, p*, w* (Hertz and rough parts), in the P* normalisation's units");
  g->add_flag("--json", gwo->json, "One JSON object: p_star, normalisation, iterations, residual, ...");
  g->add_option("--cells", gwo->cells, "Annuli of the radial grid")->check(non_negative())->capture_default_str();
  g->add_option("--extent", gwo->extent, "The grid ends where the gap reaches this [sigma]")->capture_default_str();

  auto gwt = std::make_shared<GwTableOptions>();
  auto* gt = app.add_subcommand("gw-table",
                                "Tabulate the modified model's P*(alpha', mu) for the rough-gw law's "
                                "gw-solver coefficient source");
  gt->add_option("--mu-min", gwt->grid.mu_min, "Smallest mu [-]")->capture_default_str();
  gt->add_option("--mu-max", gwt->grid.mu_max, "Largest mu [-]")->capture_default_str();
  gt->add_option("--mu-points", gwt->grid.mu_points, "Log-spaced mu nodes")
      ->check(non_negative())
      ->capture_default_str();
  gt->add_option("--mu", gwt->grid.mu_list,
                 "Explicit mu nodes instead, comma-separated (e.g. the paper's 1,2,4,10,20,35,50)")
      ->delimiter(',');
  gt->add_option("--points", gwt->grid.points, "alpha' nodes on [-3, 1]")->check(non_negative())->capture_default_str();
  gt->add_option("--case1-points", gwt->grid.case1_points, "M: case I nodes alpha = j / M")
      ->check(non_negative())
      ->capture_default_str();
  gt->add_option("--cells", gwt->cells, "Annuli of the solver's radial grid")
      ->check(non_negative())
      ->capture_default_str();
  gt->add_option("--threads", gwt->threads, "Worker threads (the table does not depend on them)")
      ->capture_default_str();
  gt->add_option("--out", gwt->out, "Table file to write")->required();
  gt->add_flag("--quiet", gwt->quiet, "No progress on stderr");
  g->callback([gwo] { write_gw(*gwo, std::cout); });
  gt->callback([gwt] {
    check_output_path(gwt->out, "--out");  // before the minutes of work
    gwt->threads = usable_threads(gwt->threads, "--threads", "sdem gw-table");
    write_gw_table(*gwt);
  });
}

}  // namespace sdem::cli
