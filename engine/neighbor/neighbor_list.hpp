#pragma once
/// Candidate pairs from linked cells: every pair (a < b) whose minimum-image centre distance is
/// below cutoff(a, b) = r_a + r_b + reach(a, b) + skin. The list is sorted by (a, b).
#include "engine/boundary/domain.hpp"
#include "engine/core/types.hpp"

#include <functional>
#include <vector>

namespace sdem {

class Parallel;

class NeighborList {
 public:
  /// cutoff(a, b) [m] for a < b; max_cutoff [m] bounds it for every pair (sets the cell size).
  using CutoffFn = std::function<double(Index, Index)>;
  /// The same for one sphere a and n partners b[i] > a at once: cut[i] = cutoff(a, b[i]) (one
  /// call per sphere instead of one per pair).
  using CutoffsFn = std::function<void(Index a, const Index* b, std::size_t n, double* cut)>;

  /// On the run's threads; the list does not depend on their number. cutoffs is called from all
  /// of them at once.
  void build(const std::vector<Vec3>& x, const Domain& domain, double max_cutoff, const CutoffsFn& cutoffs,
             Parallel& parallel);
  /// The same with one call per pair.
  void build(const std::vector<Vec3>& x, const Domain& domain, double max_cutoff, const CutoffFn& cutoff,
             Parallel& parallel) {
    build(x, domain, max_cutoff, CutoffsFn([&cutoff](Index a, const Index* b, std::size_t n, double* cut) {
            for (std::size_t i = 0; i < n; ++i) cut[i] = cutoff(a, b[i]);
          }),
          parallel);
  }

  const std::vector<Index>& first() const noexcept { return a_; }
  const std::vector<Index>& second() const noexcept { return b_; }
  std::size_t size() const noexcept { return a_.size(); }
  /// Number of cells of the last build (for diagnostics).
  std::size_t cells() const noexcept { return cell_start_.empty() ? 0 : cell_start_.size() - 1; }

 private:
  std::vector<Index> a_, b_;
  std::vector<Index> cell_of_, cell_start_, cell_items_, count_;
  std::vector<std::vector<Index>> found_;  // per block of particles: their partners (scratch)
};

/// A cache-friendly order of the particles: sorted by linked cell (z, y, x), index order within a
/// cell. Returns order[new] = old.
std::vector<Index> spatial_order(const std::vector<Vec3>& x, const Domain& domain, double max_cutoff);

/// The same candidate pairs by brute force, O(N^2): the reference for tests.
void brute_force_pairs(const std::vector<Vec3>& x, const Domain& domain, const NeighborList::CutoffFn& cutoff,
                       std::vector<Index>& a, std::vector<Index>& b);

}  // namespace sdem
