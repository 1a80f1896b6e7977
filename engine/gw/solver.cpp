#include "engine/gw/solver.hpp"

#include "engine/core/error.hpp"
#include "engine/gw/summits.hpp"

#include <Eigen/Dense>
#include <boost/math/special_functions/ellint_1.hpp>
#include <boost/math/special_functions/ellint_2.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>

namespace sdem::gw {
namespace {

constexpr double kPi = std::numbers::pi;

/// Where the grid ends: the radius at which the gap without summit deformation reaches `extent`.
double grid_end(Model model, double alpha_prime, double extent) {
  // Classic model or no Hertz part: the gap r^2/2 - alpha' (below the true one, which adds w >= 0).
  if (model == Model::classic || alpha_prime <= 0.0) return std::sqrt(2.0 * (alpha_prime + extent));
  // The Hertz gap rises from 0 at sqrt(alpha') and is below r^2/2 - alpha': bisect g_H = L.
  double lo = std::sqrt(alpha_prime), hi = std::sqrt(2.0 * (alpha_prime + extent));
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (hertz_gap(alpha_prime, mid) < extent ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace

const Eigen::MatrixXd& unit_influence(int n) {
  static std::mutex mutex;
  static std::map<int, std::unique_ptr<const Eigen::MatrixXd>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[n];
  if (!slot) {
    auto a = std::make_unique<Eigen::MatrixXd>(n, n);
    for (int i = 0; i < n; ++i) {
      const double r = i + 0.5;
      double inner = 0.0;  // disc of radius j
      for (int j = 0; j < n; ++j) {
        const double outer = disc_displacement(r, j + 1.0);
        (*a)(i, j) = outer - inner;
        inner = outer;
      }
    }
    slot = std::move(a);
  }
  return *slot;
}

std::string_view to_string(Model m) { return m == Model::classic ? "classic" : "modified"; }
std::string_view to_string(Normalisation n) { return n == Normalisation::sigma ? "sigma" : "delta"; }

double disc_displacement(double r, double b) {
  if (b <= 0.0) return 0.0;
  if (r < b) return 4.0 * b / kPi * boost::math::ellint_2(r / b);
  if (r == b) return 4.0 * b / kPi;
  const double k = b / r;
  return 4.0 * r / kPi * (boost::math::ellint_2(k) - (1.0 - k * k) * boost::math::ellint_1(k));
}

double hertz_pressure(double alpha_prime, double rho) noexcept {
  if (alpha_prime <= 0.0) return 0.0;
  const double u = 1.0 - rho * rho / alpha_prime;                 // a^2 = R delta -> alpha' in sigma units
  return u > 0.0 ? 2.0 / kPi * std::sqrt(alpha_prime * u) : 0.0;  // eq. 22
}

double hertz_displacement(double alpha_prime, double rho) noexcept {
  if (alpha_prime <= 0.0) return 0.0;
  const double q = rho * rho / alpha_prime;                                                     // r^2 / a^2
  if (q <= 1.0) return alpha_prime - 0.5 * rho * rho;                                           // eq. 25, r <= a
  return alpha_prime / kPi * (std::sqrt(q - 1.0) + (2.0 - q) * std::asin(1.0 / std::sqrt(q)));  // r > a
}

double hertz_gap(double alpha_prime, double rho) noexcept {
  if (alpha_prime <= 0.0) return 0.5 * rho * rho - alpha_prime;
  if (rho * rho <= alpha_prime) return 0.0;
  return std::max(0.0, 0.5 * rho * rho - alpha_prime + hertz_displacement(alpha_prime, rho));
}

namespace {

void check_input(double mu, double alpha_prime, const SolverOptions& o) {
  if (!(mu > 0.0 && mu <= kMaxMu)) throw InputError("mu: must be in (0, 1e12] (got " + to_text(mu) + ")");
  if (!(alpha_prime >= -3.0 && alpha_prime <= kMaxAlphaPrime))
    throw InputError("alpha': must be in [-3, 1e12]; eq. 43 starts at -3 (got " + to_text(alpha_prime) + ")");
  if (o.cells < 4 || o.cells > 4096)
    throw InputError("cells: must be in [4, 4096] (got " + std::to_string(o.cells) + ")");
  if (!(o.extent >= 4.0 && o.extent <= kMaxExtent))
    throw InputError("extent: must be in [4, 1e6] sigma (got " + to_text(o.extent) + ")");
}

// Linear interpolation of a warm start's displacement onto this grid of cell width h (zero
// beyond its end).
void warm_start(const Solution& warm, double h, Eigen::VectorXd& w) {
  const int n = static_cast<int>(w.size());
  const int m = static_cast<int>(warm.displacement.size());
  for (int i = 0; i < n; ++i) {
    const double x = (i + 0.5) * h / warm.cell_width - 0.5;
    if (x <= 0.0)
      w[i] = warm.displacement[0];
    else if (x < m - 1) {
      const int k = static_cast<int>(x);
      w[i] = warm.displacement[k] + (x - k) * (warm.displacement[k + 1] - warm.displacement[k]);
    } else
      w[i] = x < m ? warm.displacement[m - 1] : 0.0;
  }
}

}  // namespace

Solution solve(Model model, double mu, double alpha_prime, const SolverOptions& o, const Solution* warm) {
  check_input(mu, alpha_prime, o);

  const int n = o.cells;
  const bool hertz = model == Model::modified && alpha_prime > 0.0;
  const double end = grid_end(model, alpha_prime, o.extent);
  double h = end / n;
  if (hertz) {
    // Put the Hertz radius on an annulus edge: the gap rises as (r - a)^(3/2) from there, and a
    // kink inside an annulus makes the error irregular. The grid still reaches `end`.
    const int inner = static_cast<int>(std::floor(n * std::sqrt(alpha_prime) / end));
    if (inner >= 1) h = std::sqrt(alpha_prime) / inner;
  }
  const Eigen::MatrixXd& a1 = unit_influence(n);
  const double c = mu / (2.0 * std::numbers::sqrt2);  // summit pressure = c F_{3/2}(gap)

  // Geometric part of the gap at the mid-radii: the Hertz-deformed sphere (modified model) or
  // the undeformed one (classic model, whose whole deformation is w).
  Eigen::VectorXd geometric(n), w = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    const double rho = (i + 0.5) * h;
    geometric[i] = hertz ? hertz_gap(alpha_prime, rho) : 0.5 * rho * rho - alpha_prime;
  }
  if (warm && !warm->displacement.empty()) warm_start(*warm, h, w);

  Eigen::VectorXd p(n), dp(n), r(n), trial(n), pt(n);
  auto evaluate = [&](const Eigen::VectorXd& wv, Eigen::VectorXd& pv, Eigen::VectorXd* dpv, Eigen::VectorXd& rv) {
    for (int i = 0; i < n; ++i) {
      const SummitValues f = summits(geometric[i] + wv[i]);
      pv[i] = c * f.f32;
      if (dpv) (*dpv)[i] = -1.5 * c * f.f12;  // d p / d w
    }
    rv.noalias() = wv - h * (a1 * pv);
    return rv.squaredNorm();
  };

  double norm2 = evaluate(w, p, &dp, r);
  int iterations = 0;
  Eigen::MatrixXd jacobian(n, n);
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(n);
  // Converged when max |w - A p| <= tolerance max(1, max |w|): relative once w exceeds sigma,
  // since rounding in A p grows with w.
  auto converged = [&] {
    return r.lpNorm<Eigen::Infinity>() <= o.tolerance * std::max(1.0, w.lpNorm<Eigen::Infinity>());
  };
  for (; !converged(); ++iterations) {
    if (iterations == o.max_iterations)
      throw RunFailure("Greenwood-Williamson solver: no convergence after " + std::to_string(iterations) +
                       " Newton iterations (mu " + to_text(mu) + ", alpha' " + to_text(alpha_prime) + ", residual " +
                       to_text(r.lpNorm<Eigen::Infinity>()) + " sigma)");
    // J = I - h A diag(dp/dw); dp/dw <= 0, so J = I + h A |diag|.
    jacobian.noalias() = -h * (a1 * dp.asDiagonal());
    jacobian.diagonal().array() += 1.0;
    lu.compute(jacobian);
    const Eigen::VectorXd step = lu.solve(-r);
    // Backtracking (Armijo on |r|^2): halve the step until the residual falls.
    double lambda = 1.0, trial_norm2 = 0.0;
    bool decreased = false;
    for (int k = 0; k < 40 && !decreased; ++k, lambda *= 0.5) {
      trial = w + lambda * step;
      trial_norm2 = evaluate(trial, pt, nullptr, r);
      decreased = trial_norm2 <= (1.0 - 1e-4 * lambda) * norm2;
    }
    if (!decreased) {
      // No step lowers the residual: rounding in A p has been reached. Accept it if it is small
      // (1e-8 of the deformation), otherwise the iteration has failed.
      evaluate(w, p, &dp, r);
      if (r.lpNorm<Eigen::Infinity>() <= 1e-8 * std::max(1.0, w.lpNorm<Eigen::Infinity>())) break;
      throw RunFailure("Greenwood-Williamson solver: Newton stalled (mu " + to_text(mu) + ", alpha' " +
                       to_text(alpha_prime) + ", residual " + to_text(r.lpNorm<Eigen::Infinity>()) + " sigma)");
    }
    w = trial;
    norm2 = evaluate(w, p, &dp, r);
    if (!std::isfinite(norm2))
      throw RunFailure("Greenwood-Williamson solver: non-finite state (mu " + to_text(mu) + ", alpha' " +
                       to_text(alpha_prime) + ")");
  }

  Solution s;
  s.model = model;
  s.mu = mu;
  s.alpha_prime = alpha_prime;
  s.iterations = iterations;
  s.residual = r.lpNorm<Eigen::Infinity>();
  s.cell_width = h;
  // P / P_H(sigma) = (3 pi / 2) int rho p drho (P_H(sigma) = 4/3 E* sqrt(R) sigma^(3/2), eq. 28).
  double moment = 0.0;
  for (int j = 0; j < n; ++j) moment += p[j] * (2.0 * j + 1.0);  // ((j+1)^2 - j^2)
  s.rough_force_sigma = 1.5 * kPi * 0.5 * h * h * moment;
  s.force_sigma = s.rough_force_sigma + (hertz ? std::pow(alpha_prime, 1.5) : 0.0);
  if (alpha_prime > 1.0) {
    s.normalisation = Normalisation::delta;
    s.p_star = s.force_sigma / std::pow(alpha_prime, 1.5);  // P / P_H(delta)
  } else {
    s.normalisation = Normalisation::sigma;
    s.p_star = s.force_sigma;
  }
  s.displacement.assign(w.data(), w.data() + n);
  s.pressure.assign(p.data(), p.data() + n);
  if (o.estimate_grid_error) {
    // Second order: P_N - P_inf ~ (P_N - P_{N/2}) / 3.
    SolverOptions coarse = o;
    coarse.cells = n / 2;
    coarse.estimate_grid_error = false;
    const Solution c = solve(model, mu, alpha_prime, coarse, &s);
    s.grid_error = std::abs(s.p_star - c.p_star) / 3.0;
  }
  return s;
}

Profile profile(const Solution& s) {
  const int n = static_cast<int>(s.pressure.size());
  const bool hertz = s.model == Model::modified && s.alpha_prime > 0.0;
  // Scales of the normalisation x: radius sqrt(R x), pressure (2/pi) E* sqrt(x/R), height x.
  const double x = s.normalisation == Normalisation::delta ? s.alpha_prime : 1.0;
  const double radius_scale = std::sqrt(x), pressure_scale = 2.0 / kPi * std::sqrt(x), height_scale = x;
  Profile out;
  for (int i = 0; i < n; ++i) {
    const double rho = (i + 0.5) * s.cell_width;
    const double gh = hertz ? hertz_gap(s.alpha_prime, rho) : 0.5 * rho * rho - s.alpha_prime;
    out.radius.push_back(rho / radius_scale);
    out.pressure_hertz.push_back((hertz ? hertz_pressure(s.alpha_prime, rho) : 0.0) / pressure_scale);
    out.pressure_rough.push_back(s.pressure[i] / pressure_scale);
    out.displacement_hertz.push_back((hertz ? hertz_displacement(s.alpha_prime, rho) : 0.0) / height_scale);
    out.displacement_rough.push_back(s.displacement[i] / height_scale);
    out.gap.push_back((gh + s.displacement[i]) / height_scale);
  }
  return out;
}

}  // namespace sdem::gw
