#pragma once
/// Velocity-Verlet integration with Cundall's local damping, in the two halves the step is split
/// into: kick_drift (first half kick, drift, affine deformation of the periodic cell, wall
/// motion) before the forces, and gather_forces (sum of the contact forces per sphere, gravity,
/// second half kick) after them. Also the packed copy of the particles the pair loop reads.
#include "engine/contact/force_loop.hpp"
#include "engine/core/parallel.hpp"
#include "engine/state.hpp"

#include <cstdint>
#include <vector>

namespace sdem {

/// The pair loop's copy of the particle data (detail::Quad records), kept current by the drift.
struct PackedParticles {
  std::vector<detail::Quad> x, v, w;
  /// The pair loop's force [N] and torque [N m] accumulators per sphere: zero before each force
  /// loop (pack zeroes them, the gather reads and zeroes them).
  std::vector<detail::SphereSums> sums;
  bool stale = true;  ///< must be refreshed before the next force loop
  // The kicks' factors h/m [s/kg] and h/I [s/(kg m^2)] for h = dt/2 = kick_h [s]: four divisions
  // per sphere and step fewer (same bits: the same quotients, computed when h or the order changes).
  std::vector<double> kick_v, kick_w;
  double kick_h = 0.0;
  /// Forgets the factors (the particles were replaced, e.g. from a checkpoint).
  void invalidate_kick() noexcept { kick_v.clear(), kick_w.clear(), kick_h = 0.0; }
  const double* x_data() const noexcept { return x.empty() ? nullptr : x.data()->v; }
  const double* v_data() const noexcept { return v.empty() ? nullptr : v.data()->v; }
  const double* w_data() const noexcept { return w.empty() ? nullptr : w.data()->v; }
};

/// The direct accumulation with several threads: the sphere pairs cut into one contiguous range
/// per thread (at multiples of simd::kLanes; where is up to the caller: the threads' shares). A
/// sphere whose contacts all lie in one range is added to by that range's thread alone, in
/// contact order. A sphere with contacts in two ranges (near a cut, about a tenth of them) is
/// *shared*: its first range's thread adds that range's contacts directly (in contact order they
/// come first: the same partial sum as on one thread), its contacts in later ranges leave their
/// terms in ContactRecords, and the gather adds them to the partial sum in contact order. So
/// every sphere gets the same additions in the same order as on one thread, wherever the cuts are.
struct SharedSpheres {
  std::vector<std::size_t> cut;    ///< range r: contacts [cut[r], cut[r + 1])
  std::vector<std::uint8_t> side;  ///< per contact: bit 0 the first sphere's terms to the record, bit 1 the second's
  std::vector<Index> slot_of;      ///< per contact with a side bit: its record
  std::vector<std::uint8_t> is_shared;  ///< per sphere: 1 if shared
  std::vector<detail::ContactRecord> records;
  // What the plan was made for.
  std::uint64_t rebuild = ~std::uint64_t{0};
  std::size_t contacts = 0;
  bool current(std::uint64_t rebuilds, std::size_t pairs, std::size_t ranges) const noexcept {
    return rebuild == rebuilds && contacts == pairs && cut.size() == ranges + 1;
  }
};

/// Cuts the pairs of `s` at `cut` (cut.front() == 0, cut.back() == s.pairs.size(), inner cuts
/// multiples of simd::kLanes, not decreasing) and finds the shared spheres (from s.incidence).
void plan_shared(const State& s, std::vector<std::size_t> cut, std::uint64_t rebuilds, SharedSpheres& shared);

/// The same with `ranges` equal ranges.
void plan_shared(const State& s, int ranges, std::uint64_t rebuilds, SharedSpheres& shared);

/// Cundall's local damping [-] and the body acceleration [m/s^2] of the integrator.
struct VerletSettings {
  double local_damping = 0.0;
  Vec3 gravity = Vec3::Zero();
};

/// Copies the particles into `packed` and computes the kick factors for the time step dt [s].
void pack(const Particles& p, double dt, PackedParticles& packed, Parallel& parallel);

/// First half kick and drift of every sphere by s.dt, the cell's affine deformation at its
/// strain rate, wrapping into the cell, and the walls' motion. Refreshes `packed`. Returns the
/// largest squared displacement since the positions `at_build` (cell length `length_at_build`) [m^2].
/// The spheres are cut by the kick loop's own shares (Parallel::for_parts).
double kick_drift(State& s, const VerletSettings& settings, const std::vector<Vec3>& at_build,
                  const Vec3& length_at_build, PackedParticles& packed, Parallel& parallel);

/// Net force and torque of every sphere: the pair contacts' sums that the pair loop left in
/// packed.sums (read and zeroed here) or, for the spheres `shared` by two
/// ranges (null: none), their contacts' records summed in contact order; then the wall contacts
/// (in contact order) and gravity; with `kick`, the second half kick (factors from `packed`).
/// Also the net force on each wall.
void gather_forces(State& s, const VerletSettings& settings, bool kick, const SharedSpheres* shared,
                   PackedParticles& packed, Parallel& parallel);

}  // namespace sdem
