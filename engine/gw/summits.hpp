#pragma once
/// Gaussian summit integrals of the Greenwood-Williamson model (eqs. 7, 13, 23):
///
///   F_n(h) = integral_h^inf (s - h)^n phi(s) ds,   phi the standard normal density,
///
/// in units of sigma. The asperity pressure at a gap h (in sigma) is proportional to F_{3/2}(h);
/// its derivative is dF_n/dh = -n F_{n-1}(h), so Newton's Jacobian needs F_{1/2}. No truncation
/// of the Gaussian (the "no truncation"; NOTES item 6).
///
/// Evaluated from a table built once by adaptive Gauss-Kronrod quadrature on [-20, 12] (cubic
/// Hermite interpolation with the exact derivatives, of F_n / phi where h > 0; relative error
/// below 1e-8 where F_n > 1e-14), from the large-gap limit
/// F_n = 0 above 12 (F_{-1/2}(12) < 1e-31), and from the convergent-enough asymptotic series
/// E[(X - h)^n] = |h|^n sum_k C(n, 2k) (2k - 1)!! |h|^(-2k) below -20 (error below 1e-16 relative).
namespace sdem::gw {

struct SummitValues {
  double f32;  ///< F_{3/2}(h)
  double f12;  ///< F_{1/2}(h) = -(2/3) dF_{3/2}/dh
};

/// F_{3/2} and F_{1/2} at h [sigma].
SummitValues summits(double h) noexcept;

/// F_n(h) by direct adaptive quadrature, for n > -1 (slow; builds the table, and tests use it).
double summit_integral(double n, double h);

}  // namespace sdem::gw
