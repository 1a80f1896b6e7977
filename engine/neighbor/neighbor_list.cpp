#include "engine/neighbor/neighbor_list.hpp"

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"

#include <algorithm>
#include <array>
#include <cmath>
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

}  // namespace

void NeighborList::build(const std::vector<Vec3>& x, const Domain& domain, double max_cutoff, const CutoffFn& cutoff,
                         Parallel& parallel) {
  const Index n = static_cast<Index>(x.size());
  const Grid g = make_grid(x, domain, max_cutoff);
  const std::size_t n_cells = static_cast<std::size_t>(g.n[0]) * g.n[1] * g.n[2];

  // Counting sort of particles by cell: within a cell, particles stay in index order.
  cell_of_.resize(n);
  cell_start_.assign(n_cells + 1, 0);
  for (Index i = 0; i < n; ++i) {
    cell_of_[i] = g.cell(x[i]);
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(n);
  {
    std::vector<Index> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (Index i = 0; i < n; ++i) cell_items_[fill[cell_of_[i]]++] = i;
  }

  const double max_cut2 = max_cutoff * max_cutoff;
  // The minimum image with 1/L instead of a division per axis: nearbyint(d / L) and
  // nearbyint(d * (1/L)) can differ only where d / L is within rounding of +-1/2, i.e. |d| ~ L/2,
  // beyond the cutoff (checked above: L >= 2 cutoff) either way; elsewhere both give the same
  // integer and the same d - L k. So the same pairs are listed. L = 1/L = 0 on other axes.
  double period[3], inv_period[3];
  for (int k = 0; k < 3; ++k) {
    period[k] = domain.periodic[k] ? domain.length[k] : 0.0;
    inv_period[k] = domain.periodic[k] ? 1.0 / domain.length[k] : 0.0;
  }
  // Visits every b > a within the cutoff; calls emit(b). Candidate order within a is sorted later.
  auto visit = [&](Index a, auto&& emit) {
    const Vec3& xa = x[a];
    const double ax = xa.x(), ay = xa.y(), az = xa.z();
    const int ca[3] = {g.axis_cell(xa, 0), g.axis_cell(xa, 1), g.axis_cell(xa, 2)};
    for (int oz = 0; oz < g.offset_count[2]; ++oz) {
      int cz = ca[2] + g.offsets[2][oz];
      if (g.periodic[2])
        cz = (cz + g.n[2]) % g.n[2];
      else if (cz < 0 || cz >= g.n[2])
        continue;
      for (int oy = 0; oy < g.offset_count[1]; ++oy) {
        int cy = ca[1] + g.offsets[1][oy];
        if (g.periodic[1])
          cy = (cy + g.n[1]) % g.n[1];
        else if (cy < 0 || cy >= g.n[1])
          continue;
        for (int ox = 0; ox < g.offset_count[0]; ++ox) {
          int cx = ca[0] + g.offsets[0][ox];
          if (g.periodic[0])
            cx = (cx + g.n[0]) % g.n[0];
          else if (cx < 0 || cx >= g.n[0])
            continue;
          const std::size_t c = (static_cast<std::size_t>(cz) * g.n[1] + cy) * g.n[0] + cx;
          // A cell lists its particles in index order: start after a.
          const Index* first = cell_items_.data() + cell_start_[c];
          const Index* last = cell_items_.data() + cell_start_[c + 1];
          if (first == last || last[-1] <= a) continue;
          for (const Index* it = std::upper_bound(first, last, a); it != last; ++it) {
            const Index b = *it;
            const Vec3& xb = x[b];
            double dx = ax - xb.x(), dy = ay - xb.y(), dz = az - xb.z();
            dx -= period[0] * std::nearbyint(dx * inv_period[0]);
            dy -= period[1] * std::nearbyint(dy * inv_period[1]);
            dz -= period[2] * std::nearbyint(dz * inv_period[2]);
            const double r2 = dx * dx + dy * dy + dz * dz;
            if (r2 >= max_cut2) continue;
            const double cut = cutoff(a, b);
            if (r2 < cut * cut) emit(b);
          }
        }
      }
    }
  };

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
    for (Index blk = first_block; blk != end_block; ++blk) {
      std::vector<Index>& out = found_[blk];
      out.clear();
      const Index end = std::min<Index>(n, (blk + 1) * kBlock);
      for (Index a = blk * kBlock; a < end; ++a) {
        const std::size_t start = out.size();
        visit(a, [&](Index b) { out.push_back(b); });
        std::sort(out.begin() + static_cast<std::ptrdiff_t>(start), out.end());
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
