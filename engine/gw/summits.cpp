#include "engine/gw/summits.hpp"

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace sdem::gw {
namespace {

constexpr double kLow = -20.0;  ///< below: asymptotic series [sigma]
constexpr double kHigh = 12.0;  ///< above: F_n = 0 [sigma]
constexpr int kPerSigma = 64;   ///< table nodes per sigma
constexpr int kNodes = static_cast<int>((kHigh - kLow) * kPerSigma) + 1;

/// F_n for h < kLow: E[(X - h)^n] = |h|^n sum_k binom(n, 2k) E[X^2k] / |h|^2k, E[X^2k] = (2k-1)!!.
/// The terms fall by about (n - 2k)^2 / h^2 <= 1/40 each; eight terms reach 1e-17 relative.
double asymptotic(double n, double h) {
  const double x = -h;
  double sum = 0.0, moment = 1.0, power = 1.0;
  for (int k = 0; k < 8; ++k) {
    double binom = 1.0;
    for (int j = 0; j < 2 * k; ++j) binom *= (n - j) / (j + 1);
    sum += binom * moment * power;
    moment *= (2 * k + 1);
    power /= x * x;
  }
  return std::pow(x, n) * sum;
}

double phi(double h) { return std::exp(-0.5 * h * h) / std::sqrt(2.0 * std::numbers::pi); }

/// Where the gap is positive the table holds R_n = F_n / phi, which varies slowly (F_n falls like
/// phi h^(-n-1)), so the interpolation error stays small relative to F_n in the tail; where it is
/// negative, F_n itself (which grows like |h|^n). Derivatives: dF_n/dh = -n F_{n-1} and
/// dR_n/dh = h R_n - n R_{n-1}. h = 0 is a node.
struct SummitTable {
  std::vector<double> f32, f12, fm12;  ///< F_{3/2}, F_{1/2}, F_{-1/2} at kLow + i / kPerSigma
  std::vector<double> r32, r12, rm12;  ///< the same divided by phi
  SummitTable() : f32(kNodes), f12(kNodes), fm12(kNodes), r32(kNodes), r12(kNodes), rm12(kNodes) {
    for (int i = 0; i < kNodes; ++i) {
      const double h = kLow + static_cast<double>(i) / kPerSigma;
      f32[i] = summit_integral(1.5, h);
      f12[i] = summit_integral(0.5, h);
      fm12[i] = summit_integral(-0.5, h);
      const double p = phi(h);
      r32[i] = f32[i] / p;
      r12[i] = f12[i] / p;
      rm12[i] = fm12[i] / p;
    }
  }
};

const SummitTable& table() {
  static const SummitTable t;  // built once, thread-safe (C++11 static initialisation)
  return t;
}

}  // namespace

double summit_integral(double n, double h) {
  // t = u^2: F_n(h) = 2 int_0^inf u^(2n+1) phi(u^2 + h) du, a smooth integrand for n > -1.
  const double inv_sqrt_2pi = 1.0 / std::sqrt(2.0 * std::numbers::pi);
  const double power = 2.0 * n + 1.0;
  auto f = [power, h, inv_sqrt_2pi](double u) {
    const double s = u * u + h;
    const double up = power == 0.0 ? 1.0 : power == 2.0 ? u * u : power == 4.0 ? u * u * u * u : std::pow(u, power);
    return 2.0 * up * inv_sqrt_2pi * std::exp(-0.5 * s * s);
  };
  if (h >= 40.0) return 0.0;
  const double peak = std::sqrt(std::max(0.0, -h));  // where u^2 + h = 0
  const double end = std::sqrt(40.0 - h);            // phi(40) = 0 in double precision
  using Gk = boost::math::quadrature::gauss_kronrod<double, 31>;
  constexpr unsigned kDepth = 12;       // at most 2^12 pieces per interval
  constexpr double kTolerance = 1e-14;  // relative error estimate (1e-15 is below rounding)
  double sum = 0.0;
  // Split around the peak, whose width in u is about 1 / (2 peak) for a deep gap.
  const double w = 4.0 / (1.0 + 2.0 * peak);
  const double a = std::max(0.0, peak - w), b = std::min(end, peak + w);
  if (a > 0.0) sum += Gk::integrate(f, 0.0, a, kDepth, kTolerance);
  sum += Gk::integrate(f, a, b, kDepth, kTolerance);
  if (b < end) sum += Gk::integrate(f, b, end, kDepth, kTolerance);
  return sum;
}

SummitValues summits(double h) noexcept {
  if (std::isnan(h)) return {h, h};  // not a table index (the callers' domains keep h finite)
  if (h >= kHigh) return {0.0, 0.0};
  if (h < kLow) return {asymptotic(1.5, h), asymptotic(0.5, h)};
  const SummitTable& t = table();
  const double x = (h - kLow) * kPerSigma;
  const int i = std::min(static_cast<int>(x), kNodes - 2);
  const double s = x - i, dh = 1.0 / kPerSigma;
  const double h0 = kLow + i * dh, h1 = h0 + dh;
  // Cubic Hermite on [i, i+1] of R_{3/2} and R_{1/2} with their exact derivatives.
  const double h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s), h10 = s * (1.0 - s) * (1.0 - s);
  const double h01 = s * s * (3.0 - 2.0 * s), h11 = s * s * (s - 1.0);
  if (h0 < 0.0) {  // F_n directly
    const double f32 = h00 * t.f32[i] + h01 * t.f32[i + 1] - 1.5 * dh * (h10 * t.f12[i] + h11 * t.f12[i + 1]);
    const double f12 = h00 * t.f12[i] + h01 * t.f12[i + 1] - 0.5 * dh * (h10 * t.fm12[i] + h11 * t.fm12[i + 1]);
    return {f32, f12};
  }
  auto d32 = [&](int k, double hk) { return hk * t.r32[k] - 1.5 * t.r12[k]; };
  auto d12 = [&](int k, double hk) { return hk * t.r12[k] - 0.5 * t.rm12[k]; };
  const double r32 = h00 * t.r32[i] + h01 * t.r32[i + 1] + dh * (h10 * d32(i, h0) + h11 * d32(i + 1, h1));
  const double r12 = h00 * t.r12[i] + h01 * t.r12[i + 1] + dh * (h10 * d12(i, h0) + h11 * d12(i + 1, h1));
  const double p = phi(h);
  const double f32 = p * r32, f12 = p * r12;
  return {f32, f12};
}

}  // namespace sdem::gw
