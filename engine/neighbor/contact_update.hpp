#pragma once
/// Upkeep of the contact sets: when to rebuild the Verlet lists (the skin criterion), the rebuild
/// itself (sphere pairs, sphere-wall pairs, history carried over, the law's per-pair terms, who
/// touches whom), and the reordering of the particles for locality.
#include "engine/core/archive.hpp"
#include "engine/core/parallel.hpp"
#include "engine/neighbor/neighbor_list.hpp"
#include "engine/state.hpp"

#include <cstdint>
#include <vector>

namespace sdem {

class ContactUpdate {
 public:
  /// Sets the skin [m] (0: a quarter of the smallest radius) and the largest cutoff.
  void initialise(const State& s, double skin);

  /// Whether a sphere, a wall or the cell may have moved by more than the skin allows.
  bool needs_rebuild(const State& s) const;
  /// Rebuilds the contact sets; with `reorder`, sorts the particles by cell first (every
  /// kReorderInterval rebuilds); with `by_case`, orders the sphere pairs by case (case_order).
  void rebuild(State& s, Parallel& parallel, bool reorder, bool by_case);
  /// Forces a rebuild at the next check (spheres were moved from outside).
  void invalidate() noexcept { needs_rebuild_ = true; }

  /// The drift reports the largest squared displacement since the last rebuild [m^2].
  void note_displacement(double max_u2) noexcept {
    max_displacement2_ = max_u2 > max_displacement2_ ? max_u2 : max_displacement2_;
  }
  const std::vector<Vec3>& position_at_build() const noexcept { return position_at_build_; }
  const Vec3& length_at_build() const noexcept { return length_at_build_; }

  double skin() const noexcept { return skin_; }
  std::uint64_t rebuilds() const noexcept { return rebuilds_; }

  static constexpr std::uint64_t kReorderInterval = 16;

  /// The state that decides the next rebuild (checkpoints; the neighbour list is scratch).
  void save(ArchiveWriter& a) const;
  void load(ArchiveReader& a);

 private:
  template <class Archive, class Self>
  static void fields(Archive& a, Self& self);  // save() and load(), one list
  void rebuild_pairs(State& s, Parallel& parallel, bool by_case);
  void rebuild_wall_pairs(State& s) const;

  NeighborList neighbors_;
  double skin_ = 0.0;
  double max_cutoff_ = 0.0;
  std::uint64_t rebuilds_ = 0;
  bool needs_rebuild_ = true;
  std::vector<Vec3> position_at_build_;
  Vec3 length_at_build_ = Vec3::Ones();
  std::vector<double> wall_at_build_;
  double max_displacement2_ = 0.0;  // max |u|^2 since the last build, from the drift
  // The slots of s.pairs in key order at the last build, a hint for the next one's carry_from
  // (checked there: the set may have been re-keyed or loaded since). case_order moves pairs only
  // within their block of kCaseBlock (256), so each is kept as its offset in the block, one byte
  // per pair. Scratch, not saved.
  std::vector<std::uint8_t> key_slots_;
};

/// Renumbers the particles (order[new] = old) and re-keys both contact sets.
void reorder(State& s, const std::vector<Index>& order);

/// The order of the sphere pairs (first, second), sorted by key, in the pair list: by the law's
/// case within blocks of kCaseBlock contacts (case I, case II, case III, then out of reach,
/// each in key order), from the positions at the rebuild. order[slot] is the pair's index; empty
/// when that is the key order. A vector of contacts then mostly holds one case: the force loop
/// skips the vectors out of reach and the rough law the cases none of its lanes is in
/// (docs/notes/performance-journal.md, "Issue 15, fifth part"). The order of each sphere's sum changes with it,
/// not its terms.
std::vector<Index> case_order(const State& s, const std::vector<Index>& first, const std::vector<Index>& second);

/// Fills the law's per-pair constants of s.pairs (sigma, eq. 8, and Law::pair_terms), and checks
/// each rough pair with the law (InputError).
void fill_pair_terms(State& s, Parallel& parallel);

/// Rebuilds s.incidence from the contact sets.
void build_incidence(State& s);

}  // namespace sdem
