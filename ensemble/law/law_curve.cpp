#include "ensemble/law/law_curve.hpp"

#include "ensemble/io/text.hpp"

#include "engine/contact/pair_mixing.hpp"
#include "engine/contact/rough_gw.hpp"
#include "engine/core/error.hpp"

#include <cstdio>
#include <sstream>

namespace sdem {

namespace {
const char* case_name(double regime) {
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
    out << format_text("%.10e,%.10e,%.10e,%s\n", delta, r.force, r.stiffness, case_name(r.regime));
  }
}

}  // namespace sdem
