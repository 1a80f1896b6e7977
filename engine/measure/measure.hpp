#pragma once
/// Measurements on the current state of a run (free functions over a const State). Stresses are compression-positive
/// (the soil-mechanics convention), in Pa; see docs/PHYSICS.md, "Measurements".
#include "engine/core/types.hpp"

#include <array>
#include <cstddef>
#include <vector>

namespace sdem {

struct State;

/// Love-Weber stress of the sample box [Pa]: (1/V) [ sum over sphere pairs F_ab (x) l_ab
/// (minimum-image branch vector) + sum over wall contacts F (x) (x_p - x_c) ], compression +.
Mat3 contact_stress(const State& s);

/// Normal stresses on walls, averaged per axis over the walls on that axis [Pa] (diagonal;
/// zero on axes without walls).
Mat3 boundary_stress(const State& s);

/// Response of sigma_kk to an affine strain of periodic axis k: stiffness (1/V) sum k_n (n_k l_k)^2
/// [Pa] and viscous coefficient (1/V) sum gamma_n (n_k l_k)^2 [Pa s], with the k_n and gamma_n
/// the last force evaluation stored per contact (kept only while a servo runs). Used by the cell servo.
struct CellResponse {
  Vec3 stiffness;  ///< d sigma_kk / d eps_kk [Pa]
  Vec3 damping;    ///< d sigma_kk / d (d eps_kk / dt) [Pa s]
};
CellResponse cell_axis_response(const State& s);

/// What the cell servo reads each step: contact_stress and cell_axis_response from one pass over
/// the contacts (the same numbers as the two functions).
struct CellLoad {
  Mat3 stress;  ///< Love-Weber stress [Pa]
  CellResponse response;
};
CellLoad cell_load(const State& s);

/// Largest overlap over the smaller radius [-]: sphere pairs delta / min(R_a, R_b), wall
/// contacts delta / R (0 when nothing overlaps). The laboratory's overlap guard.
double max_relative_overlap(const State& s);

/// Solid volume [m^3]: spheres minus pairwise lens overlaps minus caps cut off by walls.
double solid_volume(const State& s);

/// Porosity of the sample box: 1 - solid volume / box volume [-].
double porosity(const State& s);

struct Coordination {
  std::size_t contacts;  ///< sphere-sphere contacts inside the law's reach
  std::size_t rattlers;  ///< spheres with fewer than 2 contacts (walls included)
  double mean;           ///< Z = 2 C / N [-]
  double mechanical;     ///< (2 C - N_1) / (N - N_0 - N_1), rattlers removed [-]
  std::size_t carrying;  ///< of the contacts, those with a normal force F_n > 0
  double active;         ///< 2 C_{F_n > 0} / N [-]: without contacts in reach that carry nothing
};
Coordination coordination(const State& s);

/// Contacts by case of the normal law (eq. 43): count, share of active sphere-sphere contacts,
/// mean normal force; and a histogram of delta / sigma with the mean normal force per bin
/// (rough contacts only: smooth ones have no sigma).
struct CaseStatistics {
  std::array<std::size_t, 3> count{};         ///< cases I, II, III
  std::array<double, 3> share{};              ///< of all active contacts [-]
  std::array<double, 3> mean_normal_force{};  ///< [N]
  double bin_min = -3.0;                      ///< lower edge of the first bin, delta/sigma [-]
  double bin_width = 0.25;                    ///< [-]
  std::vector<std::size_t> bin_count;         ///< contacts per bin (delta/sigma >= last edge: last bin)
  std::vector<double> bin_mean_force;         ///< [N]
};
CaseStatistics contact_cases(const State& s, double bin_min = -3.0, double bin_max = 3.0, int bins = 24);

/// Mean |net force| over spheres / mean |contact force| over active contacts [-] (0 if none).
double unbalanced_force_ratio(const State& s);

/// Translational + rotational kinetic energy of the fluctuating motion [J].
double kinetic_energy(const State& s);

/// Elastic energy stored in the contacts, spheres' and walls' [J]: per contact the normal law's
/// force integrated from where the law starts to act (a gap of its reach) to the overlap
/// (8-point Gauss-Legendre in u, delta = a + (b - a) u^2, on each piece between the law's case
/// boundaries 0 and sigma: exact for Hertz's delta^(3/2)), plus the tangential spring's
/// |F_s|^2 / (2 k_t). Rolling springs are not counted. docs/PHYSICS.md, "Loading rate".
double elastic_energy(const State& s);

/// Total linear momentum of the fluctuating motion [kg m/s].
Vec3 momentum(const State& s);

}  // namespace sdem
