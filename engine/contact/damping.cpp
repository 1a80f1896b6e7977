#include "engine/contact/damping.hpp"

#include "engine/core/error.hpp"

#include <boost/math/tools/roots.hpp>

#include <cmath>
#include <cstdint>
#include <mutex>
#include <string>
#include <unordered_map>

namespace sdem {
namespace {

// Non-dimensional Hertz collision: overlap s, time tau scaled so that the elastic force is
// s^(3/2) and the impact speed is 1. The damping force is a_d sqrt(k) s' with k = 3/2 s^(1/2),
// i.e. a_d sqrt(3/2) s^(1/4) s'. The total force is clamped at zero (no attraction).
double accel(double s, double v, double c, bool clamp) {
  if (s <= 0.0) return 0.0;
  const double rs = std::sqrt(s);
  const double f = s * rs + c * std::sqrt(rs) * v;
  return (f > 0.0 || !clamp) ? -f : 0.0;
}

}  // namespace

double restitution_from_damping_ratio(double damping_ratio, bool clamp) {
  const double c = damping_ratio * std::sqrt(1.5);
  // RK4 with a step far below the contact duration (about 3.2 time units when undamped).
  const double h = 5e-5;
  double s = 0.0, v = 1.0;
  for (std::int64_t i = 0; i < 50'000'000; ++i) {
    const double k1s = v, k1v = accel(s, v, c, clamp);
    const double k2s = v + 0.5 * h * k1v, k2v = accel(s + 0.5 * h * k1s, v + 0.5 * h * k1v, c, clamp);
    const double k3s = v + 0.5 * h * k2v, k3v = accel(s + 0.5 * h * k2s, v + 0.5 * h * k2v, c, clamp);
    const double k4s = v + h * k3v, k4v = accel(s + h * k3s, v + h * k3v, c, clamp);
    const double s_new = s + h / 6.0 * (k1s + 2.0 * k2s + 2.0 * k3s + k4s);
    const double v_new = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (s_new <= 0.0 && v_new < 0.0) return -v_new;
    // Once the clamped force is zero during rebound, the spheres separate at constant speed.
    if (clamp && v_new < 0.0 && accel(s_new, v_new, c, clamp) == 0.0) return -v_new;
    s = s_new;
    v = v_new;
  }
  return 0.0;
}

namespace {

double solve_damping_ratio(double restitution) {
  auto f = [restitution](double a) { return restitution_from_damping_ratio(a) - restitution; };
  double hi = 1.0;
  while (f(hi) > 0.0 && hi < 1e3) hi *= 2.0;
  std::uintmax_t iterations = 200;
  const auto r = boost::math::tools::toms748_solve(f, 0.0, hi, 1.0 - restitution, f(hi),
                                                   boost::math::tools::eps_tolerance<double>(40), iterations);
  return 0.5 * (r.first + r.second);
}

}  // namespace

double damping_ratio_from_restitution(double restitution) {
  if (!(restitution > 0.0 && restitution <= 1.0)) {
    throw InputError("restitution: must be in (0, 1] (got " + std::to_string(restitution) + ")");
  }
  if (restitution == 1.0) return 0.0;
  // The root costs 10-20 integrations of the collision (tens of milliseconds) and every material
  // table needs it: each simulation, each stage that changes friction, each realisation. It is a
  // function of the restitution alone, so it is solved once per value and process. (Two threads
  // asking for a new value at once may both solve it: the same bits.)
  static std::mutex mutex;
  static std::unordered_map<double, double> solved;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it = solved.find(restitution);
    if (it != solved.end()) return it->second;
  }
  const double ratio = solve_damping_ratio(restitution);
  const std::lock_guard<std::mutex> lock(mutex);
  solved.emplace(restitution, ratio);
  return ratio;
}

}  // namespace sdem
