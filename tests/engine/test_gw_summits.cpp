// The Gaussian summit integrals F_n(h) of the Greenwood-Williamson model against closed forms:
// the moments at h = 0, the modified Bessel function form of F_{-1/2}, the recurrence that links
// the three orders, and the large-overlap series.
#include "engine/gw/summits.hpp"

#include <boost/math/special_functions/bessel.hpp>
#include <boost/math/special_functions/gamma.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace sdem::gw;

namespace {
// F_n(0) = int_0^inf t^n phi(t) dt = 2^(n/2) Gamma((n + 1) / 2) / (2 sqrt(pi)).
double at_zero(double n) {
  return std::pow(2.0, n / 2.0) * std::tgamma((n + 1.0) / 2.0) / (2.0 * std::sqrt(std::numbers::pi));
}
// F_{-1/2}(h) = e^(-h^2/4) D_{-1/2}(h) / sqrt(2), D_{-1/2}(z) = sqrt(z / 2 pi) K_{1/4}(z^2 / 4), h > 0.
double fm12_bessel(double h) {
  return std::exp(-h * h / 4.0) / std::sqrt(2.0) * std::sqrt(h / (2.0 * std::numbers::pi)) *
         boost::math::cyl_bessel_k(0.25, h * h / 4.0);
}
}  // namespace

TEST_CASE("Summit integrals at zero gap equal the half-normal moments", "[gw][summits]") {
  CHECK(summit_integral(1.5, 0.0) == Approx(at_zero(1.5)).epsilon(1e-12));
  CHECK(summit_integral(0.5, 0.0) == Approx(at_zero(0.5)).epsilon(1e-12));
  CHECK(summit_integral(-0.5, 0.0) == Approx(at_zero(-0.5)).epsilon(1e-12));
  CHECK(summit_integral(0.0, 0.0) == Approx(0.5).epsilon(1e-13));  // F_0 = P(X > 0)
  const SummitValues v = summits(0.0);
  CHECK(v.f32 == Approx(at_zero(1.5)).epsilon(1e-12));
  CHECK(v.f12 == Approx(at_zero(0.5)).epsilon(1e-12));
}

TEST_CASE("F_{-1/2} matches its Bessel form and the recurrence links the orders", "[gw][summits]") {
  for (double h : {0.1, 0.5, 1.0, 2.0, 3.5, 5.0, 8.0}) {
    INFO("h = " << h);
    const double fm12 = fm12_bessel(h);
    CHECK(summit_integral(-0.5, h) == Approx(fm12).epsilon(1e-11));
    // Integration by parts with phi' = -s phi: F_{3/2} + h F_{1/2} = (1/2) F_{-1/2}.
    const SummitValues v = summits(h);
    CHECK(v.f32 + h * v.f12 == Approx(0.5 * fm12).epsilon(1e-8).margin(1e-15));
  }
  // Also through zero and deep overlaps (the recurrence holds for every h).
  for (double h : {-19.0, -7.3, -2.0, -0.4, 0.7, 4.2}) {
    INFO("h = " << h);
    const SummitValues v = summits(h);
    CHECK(v.f32 + h * v.f12 == Approx(0.5 * summit_integral(-0.5, h)).epsilon(1e-8).margin(1e-15));
  }
  // F_1(h) = phi(h) - h Q(h), the closed form for an integer order.
  for (double h : {-2.0, 0.3, 1.7}) {
    const double phi = std::exp(-0.5 * h * h) / std::sqrt(2.0 * std::numbers::pi);
    CHECK(summit_integral(1.0, h) == Approx(phi - h * 0.5 * std::erfc(h / std::sqrt(2.0))).epsilon(1e-12));
  }
}

TEST_CASE("Summit table interpolation and the deep-overlap series agree with quadrature", "[gw][summits]") {
  // Off-node points of the table (nodes every 1/64 sigma).
  for (double h = -19.99; h < 11.9; h += 0.731) {
    INFO("h = " << h);
    const SummitValues v = summits(h);
    CHECK(v.f32 == Approx(summit_integral(1.5, h)).epsilon(1e-8).margin(1e-14));
    CHECK(v.f12 == Approx(summit_integral(0.5, h)).epsilon(1e-8).margin(1e-14));
  }
  // Below the table: the asymptotic series.
  for (double h : {-20.5, -35.0, -200.0}) {
    INFO("h = " << h);
    const SummitValues v = summits(h);
    CHECK(v.f32 == Approx(summit_integral(1.5, h)).epsilon(1e-11));
    CHECK(v.f12 == Approx(summit_integral(0.5, h)).epsilon(1e-11));
  }
  // dF_{3/2}/dh = -(3/2) F_{1/2}: the interpolated pair is consistent (central difference).
  for (double h : {-5.0, -0.3, 0.9, 3.3}) {
    const double e = 1e-5;
    const double d = (summits(h + e).f32 - summits(h - e).f32) / (2 * e);
    CHECK(d == Approx(-1.5 * summits(h).f12).epsilon(1e-6));
  }
  CHECK(summits(12.5).f32 == 0.0);
  CHECK(summits(11.99).f32 < 1e-30);
}
