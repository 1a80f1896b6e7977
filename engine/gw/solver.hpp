#pragma once
/// The Greenwood-Williamson rough-sphere contact model, solved numerically: a smooth elastic
/// sphere of radius R pressed against a nominally flat rough surface of summit-height deviation
/// sigma (eq. 8 reduces two rough spheres to this), the summits Gaussian (eq. 3, no truncation),
/// each summit a Hertz contact (eq. 5), the summit pressure deforming the sphere as an elastic
/// half-space (eq. 15).
///
/// - classic model (eqs. 13-17): the summits carry everything; the gap between the deformed
///   sphere and the mean plane is d(r) = r^2 / 2R - delta + w(r) (eq. 10).
/// - modified model (eqs. 21-35): for delta > 0 the smooth part of the overlap is a Hertz contact
///   (eqs. 22, 25, 28) and the summits act on top of it; the summit gap is the separation between
///   the Hertz-deformed sphere and the mean plane plus the Greenwood-Williamson deformation,
///   d(r) = g_H(r) + w_G(r), with g_H = 0 inside the Hertz radius (eq. 23 as corrected in
///   NOTES item 6; docs/PHYSICS.md).
///
/// Non-dimensional, in sigma units (docs/PHYSICS.md, "Greenwood-Williamson solver"): heights
/// and displacements in sigma, radii in sqrt(R sigma), pressures in E* sqrt(sigma / R); then the
/// only parameters are alpha' = delta / sigma (eq. 19) and mu (eq. 18), and the summit pressure is
/// (mu / 2 sqrt 2) F_{3/2}(d). Forces come out as P / P_H(sigma) (eq. 20).
///
/// Discretisation: N equal annuli from r = 0 to where the gap without summit deformation reaches
/// `extent` sigma (the Hertz radius on an annulus edge); the pressure is constant on each annulus and the displacement
/// is collocated at the annulus mid-radii. Each annulus acts through the exact displacement of a uniform pressure on a
/// disc (complete elliptic integrals K and E), so the logarithmic singularity of the kernel of eq. 15 is integrated
/// exactly. Second order in the annulus width.
///
/// Iteration: Newton on the displacement equation w = A p(g + w), dense LU, backtracking on the
/// residual norm (a damped Newton), from zero or from a neighbouring solution.
#include <Eigen/Core>

#include <string_view>
#include <vector>

namespace sdem::gw {

enum class Model { classic, modified };
std::string_view to_string(Model m);

/// How P* is normalised, as eq. 43 does: by P_H(sigma) for alpha' <= 1 (cases II, III), by
/// P_H(delta) for alpha' > 1 (case I, alpha = 1 / alpha').
enum class Normalisation { sigma, delta };
std::string_view to_string(Normalisation n);

/// The solver's domain beyond the physics' bounds: where its arithmetic stays finite (a gap of
/// alpha' + extent squared, mu times a summit integral). Far past any rough contact of interest.
inline constexpr double kMaxMu = 1e12;          ///< [-]
inline constexpr double kMaxAlphaPrime = 1e12;  ///< [-]
inline constexpr double kMaxExtent = 1e6;       ///< [sigma]

struct SolverOptions {
  int cells = 128;                   ///< annuli of the radial grid [-]
  double extent = 8.0;               ///< the grid ends where the geometric gap reaches this [sigma]
  double tolerance = 1e-12;          ///< converged when max |w - A p| <= tolerance max(1, max |w|) [-]
  int max_iterations = 200;          ///< Newton iterations before giving up (RunFailure)
  bool estimate_grid_error = false;  ///< also solve on N/2 annuli for Solution::grid_error
};

/// One converged state. Radii, heights and pressures in the sigma units above.
struct Solution {
  Model model = Model::modified;
  double mu = 0.0;                 ///< eq. 18 [-]
  double alpha_prime = 0.0;        ///< delta / sigma, eq. 19 [-]
  double force_sigma = 0.0;        ///< P / P_H(sigma) [-]
  double rough_force_sigma = 0.0;  ///< the summits' share of force_sigma [-]
  double p_star = 0.0;             ///< force normalised as eq. 43 [-]
  Normalisation normalisation = Normalisation::sigma;
  int iterations = 0;                ///< Newton iterations [-]
  double residual = 0.0;             ///< max |w - A p| at the end [sigma]
  double grid_error = -1.0;          ///< |P*_N - P*_{N/2}| / 3, the second-order error estimate (-1: not asked)
  double cell_width = 0.0;           ///< annulus width [sqrt(R sigma)]
  std::vector<double> displacement;  ///< summit-pressure displacement at mid-radii [sigma]
  std::vector<double> pressure;      ///< summit pressure on each annulus [E* sqrt(sigma / R)]
};

/// Solves the model. `warm`, when given, is a solution at a nearby alpha' or mu whose
/// displacement starts the iteration. InputError for mu outside (0, kMaxMu], alpha' outside
/// [-3, kMaxAlphaPrime], extent outside [4, kMaxExtent] or cells outside [4, 4096];
/// RunFailure if Newton does not converge.
Solution solve(Model model, double mu, double alpha_prime, const SolverOptions& options = {},
               const Solution* warm = nullptr);

/// The profile at the mid-radii of a solution, in the units of its normalisation: radii by
/// sqrt(R x), pressures by the Hertz peak pressure (2/pi) E* sqrt(x / R) at overlap x, heights by x,
/// with x = sigma or delta. For the classic model the Hertz columns are zero and the rough ones
/// hold everything.
struct Profile {
  std::vector<double> radius;
  std::vector<double> pressure_hertz, pressure_rough;
  std::vector<double> displacement_hertz, displacement_rough;
  std::vector<double> gap;  ///< summit gap d(r) between the deformed sphere and the mean plane
};
Profile profile(const Solution& s);

/// Hertz quantities of the modified model in sigma units, for alpha' > 0 (zero otherwise):
/// pressure (eq. 22), displacement (eq. 25) and the gap between the deformed sphere and the mean
/// plane, all at radius rho [sqrt(R sigma)].
double hertz_pressure(double alpha_prime, double rho) noexcept;
double hertz_displacement(double alpha_prime, double rho) noexcept;
double hertz_gap(double alpha_prime, double rho) noexcept;

/// Influence matrix of n annuli of unit width, E* = 1: entry (i, j) is the displacement at radius
/// i + 1/2 of a unit pressure on [j, j + 1]. The matrix for width h is h times this one (the disc
/// displacement is homogeneous of degree 1 in lengths), so one serves every grid of n annuli.
/// Built once per n, thread-safe.
const Eigen::MatrixXd& unit_influence(int n);

/// Surface displacement at radius r of a unit uniform pressure on the disc of radius b, for
/// E* = 1 (Johnson, Contact Mechanics, 1985, section 3.4, with 1 / E* for (1 - nu^2) / E).
/// r = b is allowed.
double disc_displacement(double r, double b);

}  // namespace sdem::gw
