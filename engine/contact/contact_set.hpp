#pragma once
/// Per-contact state, as structure of arrays: the candidate pairs of the Verlet list, their
/// history (kept across rebuilds, reset when the pair leaves the law's reach), the results of the
/// last force evaluation (one slot per contact: disjoint writes), and the law's per-pair terms
/// (recomputed at each rebuild). The history and result columns are declared once, in
/// state_columns(); carrying history, re-keying, clearing and permuting all go through it.
#include "engine/contact/normal.hpp"
#include "engine/core/types.hpp"

#include <array>
#include <tuple>
#include <vector>

namespace sdem {

/// A column of 3-vectors stored as three arrays (x, y, z), so that the force loop loads and
/// stores several contacts with vector instructions.
struct Vec3Column {
  LineVector<double> x, y, z;

  Vec3 operator[](std::size_t k) const noexcept { return Vec3(x[k], y[k], z[k]); }
  void set(std::size_t k, const Vec3& v) noexcept {
    x[k] = v.x();
    y[k] = v.y();
    z[k] = v.z();
  }
  void resize(std::size_t n) {
    x.resize(n);
    y.resize(n);
    z.resize(n);
  }
  std::size_t size() const noexcept { return x.size(); }
  bool empty() const noexcept { return x.empty(); }
};

/// How a column changes when the two bodies of a pair swap roles (first <-> second).
enum class PairOrientation {
  keeps,  ///< a scalar, or a quantity symmetric in the pair
  flips,  ///< a vector acting on the first body from the second
};

struct ContactSet;

/// The sphere pairs are ordered by the law's case within blocks of this many contacts at each
/// rebuild (a multiple of every vector width; contact_update.hpp, case_order).
inline constexpr std::size_t kCaseBlock = 256;

/// Whether a column carries over from step to step (history) or is rewritten for every contact
/// by each force evaluation (result).
enum class ColumnKind { history, result };

/// One declared state column of a ContactSet.
template <class Column>
struct StateColumn {
  Column ContactSet::*member;
  PairOrientation orientation;
  ColumnKind kind;
};

struct ContactSet {
  // Keys: sphere-sphere pairs (first < second), or (sphere, wall index) for wall contacts.
  LineVector<Index> first;
  LineVector<Index> second;

  // History, keyed by the pair.
  Vec3Column tangential;                    ///< elastic tangential force F_s on first from second [N]
  LineVector<double> tangential_stiffness;  ///< k_t of the last step [N/m] (rescales F_s on unloading)
  Vec3Column rolling;                       ///< relative rolling rotation [rad] (empty without rolling)

  // Results of the last force evaluation.
  Vec3Column force;                ///< total force on `first` [N]
  Vec3Column moment;               ///< n x F_t [N]: torque on a body = -(lever arm) x moment
  Vec3Column rolling_torque;       ///< rolling torque on `first` [N m] (empty without rolling)
  LineVector<double> overlap;      ///< delta [m], negative across a gap
  LineVector<double> stiffness;    ///< dF_n/d(delta) of the normal law [N/m], 0 out of reach (servos)
  LineVector<double> damping;      ///< its viscous coefficient gamma [N s/m], 0 out of reach (servos)
  LineVector<ContactCase> regime;  ///< branch of the normal law, none if out of reach

  // Per-pair constants, filled at each rebuild (sphere pairs): R* and m* for every law, so that
  // the force loop divides less; for laws that use roughness (empty otherwise) sigma of the pair
  // (eq. 8) and the law's own pair terms (Law::pair_terms).
  LineVector<double> effective_radius;                  ///< R* [m]
  LineVector<double> effective_mass;                    ///< m* [kg]
  LineVector<double> roughness;                         ///< [m]
  std::array<LineVector<double>, kMaxPairTerms> terms;  ///< units per law
  bool all_rough = false;                               ///< every pair has roughness > 0
  /// Whether `moment` is kept: the wall contacts' gather reads it; the pair loop adds the sphere
  /// pairs' torques to the spheres itself and leaves their column empty (24 bytes per contact).
  bool keeps_moment = true;
  /// Whether `stiffness` and `damping` are kept: the servos read them; without an active servo
  /// the loop stores neither (16 bytes per contact and step) and the columns stay empty.
  bool keeps_response = true;

  /// The history and result columns with how each changes when the pair's order flips.
  static constexpr auto state_columns() {
    using O = PairOrientation;
    constexpr ColumnKind H = ColumnKind::history, R = ColumnKind::result;
    return std::make_tuple(StateColumn<Vec3Column>{&ContactSet::tangential, O::flips, H},
                           StateColumn<LineVector<double>>{&ContactSet::tangential_stiffness, O::keeps, H},
                           StateColumn<Vec3Column>{&ContactSet::rolling, O::flips, H},
                           StateColumn<Vec3Column>{&ContactSet::force, O::flips, R},
                           // n and F_t both flip sign: the moment n x F_t is unchanged.
                           StateColumn<Vec3Column>{&ContactSet::moment, O::keeps, R},
                           StateColumn<Vec3Column>{&ContactSet::rolling_torque, O::flips, R},
                           StateColumn<LineVector<double>>{&ContactSet::overlap, O::keeps, R},
                           StateColumn<LineVector<double>>{&ContactSet::stiffness, O::keeps, R},
                           StateColumn<LineVector<double>>{&ContactSet::damping, O::keeps, R},
                           StateColumn<LineVector<ContactCase>>{&ContactSet::regime, O::keeps, R});
  }
  /// f(column, orientation, kind) for every state column (rolling columns are empty without rolling).
  template <class F>
  void for_each_state(F&& f) {
    std::apply([&](const auto&... c) { (f(this->*c.member, c.orientation, c.kind), ...); }, state_columns());
  }
  /// f(column of a, column of b, orientation, kind) for every state column.
  template <class F>
  static void for_each_state(ContactSet& a, ContactSet& b, F&& f) {
    std::apply([&](const auto&... c) { (f(a.*c.member, b.*c.member, c.orientation, c.kind), ...); }, state_columns());
  }

  std::size_t size() const noexcept { return first.size(); }
  /// Number of contacts inside the law's reach at the last evaluation.
  std::size_t active() const noexcept;
  /// Resizes the keys and the state columns to n (rolling columns only if `with_rolling`; result
  /// columns only if `with_results`; `moment` only if keeps_moment, `stiffness` and `damping`
  /// only if keeps_response), leaving the per-pair constants alone.
  void resize(std::size_t n, bool with_rolling, bool with_results = true);
  /// For the sphere pairs: no `moment` column (the pair loop adds their torques to the spheres),
  /// and `stiffness` and `damping` sized when `response`, else empty (a checkpoint may come from a
  /// run that kept other ones).
  void keep_columns(bool response);
  /// Frees the result columns and the per-pair constants (a rebuild recomputes both).
  void drop_results();
  /// Zero history and results in slot k (regime none).
  void clear(std::size_t k);
  /// Copies the history of the pairs that are in both `old` and here, matched by key; either set
  /// may be in any order (the pair list is ordered by case within blocks, case_order). The
  /// results are left to the next force evaluation. `key_slots`, if given, lists this set's slots
  /// in key order (the rebuild knows them); else they are found. `old_key_slots`, if given, is
  /// a hint for old's: used if it lists old's slots in key order, else they are found.
  void carry_from(ContactSet& old, const std::vector<Index>* key_slots = nullptr,
                  const std::vector<Index>* old_key_slots = nullptr);
  /// Renumbers the bodies after the particles were reordered (old p -> index_of[p]); with
  /// `pairs`, both keys are particles and each pair is put back in first < second order (its
  /// flipping columns change sign). Sorts the set by key again.
  void rekey(const std::vector<Index>& index_of, bool pairs);
};

}  // namespace sdem
