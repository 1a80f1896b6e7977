#include "ensemble/commands/law.hpp"

#include "ensemble/commands/command.hpp"

#include "ensemble/io/text.hpp"

#include "engine/contact/pair_mixing.hpp"
#include "engine/contact/rough_gw.hpp"
#include "engine/core/error.hpp"

#include <cstdio>
#include <sstream>

namespace sdem {

namespace {
const char* regime_name(double regime) {
  switch (to_case(regime)) {
    case ContactCase::I:
      return "I";
    case ContactCase::II:
      return "II";
    case ContactCase::III:
      return "III";
    default:
      return "none";
  }
}
}  // namespace

void write_law_curve(const LawCurveOptions& o, std::ostream& out) {
  if (!(o.sigma >= 0.0)) throw InputError("--sigma: roughness must be >= 0 m (got " + to_text(o.sigma) + ")");
  if (!(o.radius > 0.0))
    throw InputError("--radius: the effective radius R* must be > 0 m (got " + to_text(o.radius) + ")");
  if (!(o.modulus > 0.0))
    throw InputError("--modulus: the effective modulus E* must be > 0 Pa (got " + to_text(o.modulus) + ")");
  if (o.points < 2) throw InputError("--points: must be >= 2 (got " + std::to_string(o.points) + ")");
  const RoughCoefficients source = parse_rough_coefficients(o.coefficients, "--coefficients");
  RoughGwParams params;
  params.mu = o.mu;
  params.coefficients = source;
  try {
    validate(params, "");
  } catch (const InputError& e) {  // the law's message "/mu: ...", named after the option
    const std::string m = e.what();
    throw InputError("--mu" + m.substr(m.find(':')));
  }
  const RoughGwNormal law(params);
  const double scale = o.sigma > 0.0 ? o.sigma : 0.01 * o.radius;
  const double from = o.has_from ? o.from : (o.sigma > 0.0 ? -3.5 * scale : 0.0);
  const double to = o.has_to ? o.to : 3.0 * scale;
  if (!(to > from))
    throw InputError("--to: must be greater than --from (got from " + to_text(from) + ", to " + to_text(to) + ")");
  out << "overlap,force,stiffness,case\n";
  for (int i = 0; i < o.points; ++i) {
    const double delta = from + (to - from) * i / (o.points - 1);
    const NormalResult r = law.evaluate(kinematics(law, PairGeometry{o.sigma, o.radius, o.modulus}, delta));
    out << format_text("%.10e,%.10e,%.10e,%s\n", delta, r.force, r.stiffness, regime_name(r.regime));
  }
}

}  // namespace sdem

namespace sdem::cli {

void add_law_command(CLI::App& app, CommandContext&) {
  auto o = std::make_shared<LawCurveOptions>();
  auto* l = app.add_subcommand("law", "Print the rough-gw normal law (eq. 43) as CSV: overlap,force,stiffness,case");
  l->add_option("--mu", o->mu, "Roughness parameter mu of eq. 18, in [1, 50] ([0.5, 100] for gw-solver) [-]")
      ->capture_default_str();
  l->add_option("--sigma", o->sigma, "Roughness sigma of the pair, eq. 8 [m]")->required();
  l->add_option("--radius", o->radius, "Effective radius R* [m]")->required();
  l->add_option("--modulus", o->modulus, "Effective modulus E* [Pa]")->required();
  l->add_option("--coefficients", o->coefficients, "Coefficient source: table, closed-form or gw-solver")
      ->capture_default_str();
  auto* from = l->add_option("--from", o->from, "First overlap [m], negative for a gap (default -3.5 sigma)");
  auto* to = l->add_option("--to", o->to, "Last overlap [m] (default 3 sigma)");
  l->add_option("--points", o->points, "Number of points")->check(non_negative())->capture_default_str();
  l->callback([o, from, to] {
    o->has_from = from->count() > 0;
    o->has_to = to->count() > 0;
    write_law_curve(*o, std::cout);
  });
}

}  // namespace sdem::cli
