#include "engine/neighbor/neighbor_list.hpp"

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/simd.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace sdem {
namespace {

struct Grid {
  std::array<int, 3> n{1, 1, 1};
  Vec3 lo = Vec3::Zero();
  Vec3 inv_h = Vec3::Zero();
  // Cell offsets to visit along each axis, without duplicates (an axis with one or two periodic
  // cells would otherwise visit the same cell twice).
  std::array<std::array<int, 3>, 3> offsets{};
  std::array<int, 3> offset_count{};
  std::array<bool, 3> periodic{};

  int axis_cell(const Vec3& x, int k) const {
    const int c = static_cast<int>(std::floor((x[k] - lo[k]) * inv_h[k]));
    return std::clamp(c, 0, n[k] - 1);
  }
  Index cell(const Vec3& x) const {
    return static_cast<Index>((axis_cell(x, 2) * n[1] + axis_cell(x, 1)) * n[0] + axis_cell(x, 0));
  }
};

Grid make_grid(const std::vector<Vec3>& x, const Domain& domain, double max_cutoff) {
  Grid g;
  const std::size_t n_particles = x.size();
  // At most about two cells per particle on non-periodic axes keeps memory linear in N.
  for (int k = 0; k < 3; ++k) {
    g.periodic[k] = domain.periodic[k];
    double lo, extent;
    if (domain.periodic[k]) {
      lo = domain.lo[k];
      extent = domain.length[k];
      if (extent < 2.0 * max_cutoff) {
        throw InputError("periodic length along " + std::string(1, "xyz"[k]) + " (" + std::to_string(extent) +
                         " m) is below twice the interaction cutoff (" + std::to_string(2.0 * max_cutoff) +
                         " m): enlarge the cell or use fewer, smaller particles per cell");
      }
    } else {
      double mn = std::numeric_limits<double>::max(), mx = -mn;
      for (const Vec3& p : x) {
        mn = std::min(mn, p[k]);
        mx = std::max(mx, p[k]);
      }
      if (n_particles == 0) mn = mx = 0.0;
      lo = mn;
      extent = std::max(mx - mn, max_cutoff);
    }
    int cells = std::max(1, static_cast<int>(std::floor(extent / max_cutoff)));
    g.n[k] = cells;
    g.lo[k] = lo;
    g.inv_h[k] = cells / extent;
  }
  // Bound the total number of cells by ~2N + 27 (sparse non-periodic extents).
  while (static_cast<double>(g.n[0]) * g.n[1] * g.n[2] > 2.0 * n_particles + 27.0) {
    int k = static_cast<int>(std::max_element(g.n.begin(), g.n.end()) - g.n.begin());
    if (g.n[k] == 1) break;
    const double extent = g.n[k] / g.inv_h[k];
    g.n[k] = std::max(1, g.n[k] / 2);
    g.inv_h[k] = g.n[k] / extent;
  }
  for (int k = 0; k < 3; ++k) {
    if (g.n[k] == 1) {
      g.offsets[k] = {0, 0, 0};
      g.offset_count[k] = 1;
    } else if (g.n[k] == 2 && g.periodic[k]) {
      g.offsets[k] = {0, 1, 0};
      g.offset_count[k] = 2;
    } else {
      g.offsets[k] = {-1, 0, 1};
      g.offset_count[k] = 3;
    }
  }
  return g;
}

// The cells next to each cell along each axis, without duplicates; along x as runs of
// consecutive cells (ranges of the cell-ordered items: a row of cells is contiguous there), at
// most two.
struct NearCells {
  std::array<std::vector<std::array<int, 3>>, 3> near;
  std::array<std::vector<int>, 3> near_count;
  std::vector<std::array<int, 4>> x_runs;  // (first, last) cells, twice
  std::vector<int> x_run_count;
};

NearCells near_cells(const Grid& g) {
  NearCells nc;
  auto& near = nc.near;
  auto& near_count = nc.near_count;
  for (int k = 0; k < 3; ++k) {
    near[k].resize(static_cast<std::size_t>(g.n[k]));
    near_count[k].resize(static_cast<std::size_t>(g.n[k]));
    for (int c = 0; c < g.n[k]; ++c) {
      int count = 0;
      std::array<int, 3> cells{};
      for (int o = 0; o < g.offset_count[k]; ++o) {
        int cc = c + g.offsets[k][o];
        if (g.periodic[k])
          cc = (cc + g.n[k]) % g.n[k];
        else if (cc < 0 || cc >= g.n[k])
          continue;
        cells[count++] = cc;
      }
      for (int i = 1; i < count; ++i)  // at most three: in ascending order
        for (int j = i; j > 0 && cells[j - 1] > cells[j]; --j) std::swap(cells[j - 1], cells[j]);
      near[k][c] = cells;
      near_count[k][c] = count;
    }
  }
  nc.x_runs.resize(static_cast<std::size_t>(g.n[0]));
  nc.x_run_count.resize(static_cast<std::size_t>(g.n[0]));
  for (int c = 0; c < g.n[0]; ++c) {
    const std::array<int, 3>& cells = near[0][c];
    int runs = 0;
    std::array<int, 4> r{};
    for (int i = 0; i < near_count[0][c]; ++i) {
      if (runs > 0 && cells[i] == r[2 * runs - 1] + 1) {
        r[2 * runs - 1] = cells[i];
      } else {
        r[2 * runs] = r[2 * runs + 1] = cells[i];
        ++runs;
      }
    }
    nc.x_runs[c] = r;
    nc.x_run_count[c] = runs;
  }
  return nc;
}

// Visits every b > a within the cutoff and appends them to `out`, sorted. The candidates within
// max_cutoff are gathered first without a branch on the pair (about half of those visited are
// below a), then tested against their own cutoff. `scratch` holds them.
struct PairVisitor {
  const std::vector<Vec3>& x;
  const Grid& g;
  const NearCells& cells;
  const std::vector<Index>& cell_start_;
  const std::vector<Index>& cell_items_;
  const std::array<std::vector<double>, 3>& cell_x;
  double max_cut2;
  std::array<double, 3> period, inv_period;  // L and 1/L on periodic axes, 0 elsewhere
  const NeighborList::CutoffsFn& cutoffs;

  void operator()(Index a, std::vector<Index>& out, std::vector<Index>& scratch,
                  std::vector<double>& scratch_r2) const {
    const auto& near = cells.near;
    const auto& near_count = cells.near_count;
    const auto& x_runs = cells.x_runs;
    const auto& x_run_count = cells.x_run_count;
    const Vec3& xa = x[a];
    const double ax = xa.x(), ay = xa.y(), az = xa.z();
    const int ca[3] = {g.axis_cell(xa, 0), g.axis_cell(xa, 1), g.axis_cell(xa, 2)};
    // f(row, first cell, last cell) for each run of consecutive cells around a: the 27 cells (or
    // fewer on small or closed axes) as at most 2 runs in each of the 9 rows.
    auto for_each_run = [&](auto&& f) {
      for (int iz = 0; iz < near_count[2][ca[2]]; ++iz)
        for (int iy = 0; iy < near_count[1][ca[1]]; ++iy) {
          const std::size_t row = (static_cast<std::size_t>(near[2][ca[2]][iz]) * g.n[1] + near[1][ca[1]][iy]) * g.n[0];
          for (int run = 0; run < x_run_count[ca[0]]; ++run) f(row, x_runs[ca[0]][2 * run], x_runs[ca[0]][2 * run + 1]);
        }
    };
    std::size_t visited = 0;
    for_each_run([&](std::size_t row, int first, int last) {
      visited += cell_start_[row + last + 1] - cell_start_[row + first];
    });
    if (scratch.size() < visited + 4) {  // + the lanes written past the last kept one
      scratch.resize(visited + 4);
      scratch_r2.resize(2 * visited + 4);
    }
    Index* cand = scratch.data();
    double* cand_r2 = scratch_r2.data();
    std::size_t m = 0;
    using simd::Record;
    using simd::RecordMask;
    using Index4 = Index __attribute__((vector_size(4 * sizeof(Index))));
    const Record ax4 = Record{} + ax, ay4 = Record{} + ay, az4 = Record{} + az;
    const Record max_cut2_4 = Record{} + max_cut2;
    const Index4 a4 = Index4{} + a;
    const RecordMask lane{0, 1, 2, 3};
    for_each_run([&](std::size_t row, int cx, int cx_last) {
      // A cell lists its particles in index order: the leading cells of the run with none
      // after a have nothing to visit.
      while (cx <= cx_last &&
             (cell_start_[row + cx] == cell_start_[row + cx + 1] || cell_items_[cell_start_[row + cx + 1] - 1] <= a))
        ++cx;
      if (cx > cx_last) return;
      const std::size_t j_end = cell_start_[row + cx_last + 1];
      // Four candidates at a time; each lane the scalar operations of one pair, so the same
      // r^2 and the same pairs (lanes past the run and pairs with b <= a are masked out).
      for (std::size_t j = cell_start_[row + cx]; j < j_end; j += 4) {
        Record bx, by, bz;
        Index4 b4;
        std::memcpy(&bx, cell_x[0].data() + j, sizeof bx);
        std::memcpy(&by, cell_x[1].data() + j, sizeof by);
        std::memcpy(&bz, cell_x[2].data() + j, sizeof bz);
        std::memcpy(&b4, cell_items_.data() + j, sizeof b4);
        Record dx = ax4 - bx, dy = ay4 - by, dz = az4 - bz;
        dx -= period[0] * simd::round_lanes<simd::Rounding::nearest>(dx * inv_period[0]);
        dy -= period[1] * simd::round_lanes<simd::Rounding::nearest>(dy * inv_period[1]);
        dz -= period[2] * simd::round_lanes<simd::Rounding::nearest>(dz * inv_period[2]);
        const Record r2 = dx * dx + dy * dy + dz * dz;
        const RecordMask keep = (r2 < max_cut2_4) & __builtin_convertvector(b4 > a4, RecordMask) &
                                (lane < static_cast<std::int64_t>(j_end - j));
        // Every lane written, the kept ones kept: no branch on how many (under one in
        // four, unpredictably).
        const unsigned bits = simd::lane_bits(keep);
        for (int i = 0; i < 4; ++i) {
          cand[m] = b4[i];
          cand_r2[m] = r2[i];
          m += (bits >> i) & 1u;
        }
      }
    });
    const std::size_t start = out.size();
    double* cut = cand_r2 + visited + 4;  // scratch_r2 holds twice the candidates
    cutoffs(a, cand, m, cut);
    std::size_t count = 0;
    for (std::size_t i = 0; i < m; ++i) {  // kept in place, without a branch, as above
      cand[count] = cand[i];
      count += static_cast<std::size_t>(cand_r2[i] < cut[i] * cut[i]);
    }
    out.insert(out.end(), cand, cand + count);
    // A few partners, in cell order: insertion sort.
    for (std::size_t i = start + 1; i < out.size(); ++i) {
      const Index v = out[i];
      std::size_t j = i;
      for (; j > start && out[j - 1] > v; --j) out[j] = out[j - 1];
      out[j] = v;
    }
  }
};

// Counting sort of the particles by cell: cell_of_[i], cell_start_ (cell c's items are
// cell_start_[c] .. cell_start_[c + 1]), cell_items_, and their positions as columns.
void sort_by_cell(const std::vector<Vec3>& x, const Grid& g, std::vector<Index>& cell_of_,
                  std::vector<Index>& cell_start_, std::vector<Index>& cell_items_,
                  std::array<std::vector<double>, 3>& cell_x) {
  const Index n = static_cast<Index>(x.size());
  const std::size_t n_cells = static_cast<std::size_t>(g.n[0]) * g.n[1] * g.n[2];
  // Counting sort of particles by cell: within a cell, particles stay in index order.
  cell_of_.resize(n);
  cell_start_.assign(n_cells + 1, 0);
  for (Index i = 0; i < n; ++i) {
    cell_of_[i] = g.cell(x[i]);
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  // The positions in the same order (x, y, z columns), so that the candidates of a run of cells
  // are loaded four at a time; three entries of padding after the last (read, masked out). Scratch
  // of this build only (24 bytes per sphere not kept between rebuilds).
  cell_items_.assign(n + 3, 0);
  for (auto& column : cell_x) column.assign(n + 3, 0.0);
  {
    std::vector<Index> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (Index i = 0; i < n; ++i) {
      const Index j = fill[cell_of_[i]]++;
      cell_items_[j] = i;
      for (int k = 0; k < 3; ++k) cell_x[k][j] = x[i][k];
    }
  }
}

}  // namespace

void NeighborList::build(const std::vector<Vec3>& x, const Domain& domain, double max_cutoff, const CutoffsFn& cutoffs,
                         Parallel& parallel) {
  const Index n = static_cast<Index>(x.size());
  const Grid g = make_grid(x, domain, max_cutoff);
  std::array<std::vector<double>, 3> cell_x;
  sort_by_cell(x, g, cell_of_, cell_start_, cell_items_, cell_x);
  // The minimum image with 1/L instead of a division per axis: nearbyint(d / L) and
  // nearbyint(d * (1/L)) can differ only where d / L is within rounding of +-1/2, i.e. |d| ~ L/2,
  // beyond the cutoff (checked above: L >= 2 cutoff) either way; elsewhere both give the same
  // integer and the same d - L k. So the same pairs are listed. L = 1/L = 0 on other axes.
  std::array<double, 3> period{}, inv_period{};
  for (int k = 0; k < 3; ++k) {
    period[k] = domain.periodic[k] ? domain.length[k] : 0.0;
    inv_period[k] = domain.periodic[k] ? 1.0 / domain.length[k] : 0.0;
  }
  const NearCells cells = near_cells(g);
  const PairVisitor visit{x,      g,          cells,  cell_start_, cell_items_, cell_x, max_cutoff * max_cutoff,
                          period, inv_period, cutoffs};
  // One pass over fixed blocks of particles: each block lists its particles' partners (sorted per
  // particle) in its own buffer, then the buffers are concatenated in block order. The blocks do
  // not depend on the number of threads, so neither does the list.
  constexpr Index kBlock = 256;
  const Index blocks = (n + kBlock - 1) / kBlock;
  found_.resize(blocks);
  count_.assign(n + 1, 0);
  // body(first block, end block) over all blocks, in one part per thread.
  auto for_blocks = [&](auto&& body) {
    parallel.for_range(blocks, 1,
                       [&](std::size_t b, std::size_t e) { body(static_cast<Index>(b), static_cast<Index>(e)); });
  };
  for_blocks([&](Index first_block, Index end_block) {
    std::vector<Index> scratch;
    std::vector<double> scratch_r2;
    for (Index blk = first_block; blk != end_block; ++blk) {
      std::vector<Index>& out = found_[blk];
      out.clear();
      const Index end = std::min<Index>(n, (blk + 1) * kBlock);
      for (Index a = blk * kBlock; a < end; ++a) {
        const std::size_t start = out.size();
        visit(a, out, scratch, scratch_r2);
        count_[a + 1] = static_cast<Index>(out.size() - start);
      }
    }
  });
  for (Index a = 0; a < n; ++a) count_[a + 1] += count_[a];
  const std::size_t total = count_[n];
  a_.resize(total);
  b_.resize(total);
  for_blocks([&](Index first_block, Index end_block) {
    for (Index blk = first_block; blk != end_block; ++blk) {
      const Index end = std::min<Index>(n, (blk + 1) * kBlock);
      std::copy(found_[blk].begin(), found_[blk].end(), b_.begin() + count_[blk * kBlock]);
      for (Index a = blk * kBlock; a < end; ++a) std::fill(a_.begin() + count_[a], a_.begin() + count_[a + 1], a);
    }
  });
}

std::vector<Index> spatial_order(const std::vector<Vec3>& x, const Domain& domain, double max_cutoff) {
  const Grid g = make_grid(x, domain, max_cutoff);
  const std::size_t n_cells = static_cast<std::size_t>(g.n[0]) * g.n[1] * g.n[2];
  std::vector<Index> start(n_cells + 1, 0), cell(x.size()), order(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    cell[i] = g.cell(x[i]);
    ++start[cell[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) start[c + 1] += start[c];
  for (std::size_t i = 0; i < x.size(); ++i) order[start[cell[i]]++] = static_cast<Index>(i);
  return order;
}

void brute_force_pairs(const std::vector<Vec3>& x, const Domain& domain, const NeighborList::CutoffFn& cutoff,
                       std::vector<Index>& a, std::vector<Index>& b) {
  a.clear();
  b.clear();
  const Index n = static_cast<Index>(x.size());
  for (Index i = 0; i < n; ++i) {
    for (Index j = i + 1; j < n; ++j) {
      const double cut = cutoff(i, j);
      if (domain.minimum_image(x[i] - x[j]).squaredNorm() < cut * cut) {
        a.push_back(i);
        b.push_back(j);
      }
    }
  }
}

}  // namespace sdem
