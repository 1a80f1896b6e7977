#include "engine/neighbor/contact_update.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sdem {

void ContactUpdate::initialise(const State& s, double skin) {
  const Particles& p = s.particles;
  double r_min = std::numeric_limits<double>::max(), r_max = 0.0, roughness_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    r_min = std::min(r_min, p.radius[i]);
    r_max = std::max(r_max, p.radius[i]);
    roughness_max = std::max(roughness_max, p.roughness[i]);
  }
  if (p.size() == 0) r_min = r_max = 0.0;
  skin_ = skin > 0.0 ? skin : 0.25 * r_min;
  // sqrt(2) roughness_max bounds the combined roughness of any pair (eq. 8).
  max_cutoff_ = 2.0 * r_max + s.model.reach(std::sqrt(2.0) * roughness_max) + skin_;
}

template <class Archive, class Self>
void ContactUpdate::fields(Archive& a, Self& self) {
  a.value(self.skin_);
  a.value(self.max_cutoff_);
  a.value(self.rebuilds_);
  a.value(self.needs_rebuild_);
  a.vector(self.position_at_build_);
  a.value(self.length_at_build_);
  a.vector(self.wall_at_build_);
  a.value(self.max_displacement2_);
}

void ContactUpdate::save(ArchiveWriter& a) const { fields(a, *this); }
void ContactUpdate::load(ArchiveReader& a) { fields(a, *this); }

bool ContactUpdate::needs_rebuild(const State& s) const {
  if (needs_rebuild_) return true;
  const double u = std::sqrt(max_displacement2_);
  double strain = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (s.domain.periodic[k]) strain = std::max(strain, std::abs(s.domain.length[k] / length_at_build_[k] - 1.0));
  }
  if (2.0 * u + strain * max_cutoff_ >= skin_) return true;
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    if (u + std::abs(s.walls[w].position - wall_at_build_[w]) >= skin_) return true;
  }
  return false;
}

void ContactUpdate::rebuild(State& s, Parallel& parallel, bool reorder_particles, bool by_case) {
  // Only the history and the keys of the old sets are needed from here on: the next force
  // evaluation rewrites every result, and the per-pair constants are recomputed for the new list.
  s.pairs.drop_results();
  s.wall_pairs.drop_results();
  // Reorder at the first build and then every kReorderInterval builds: spheres move little
  // between builds, and the sort costs about as much as the build itself.
  if (reorder_particles && rebuilds_ % kReorderInterval == 0)
    reorder(s, spatial_order(s.particles.position, s.domain, max_cutoff_));
  rebuild_pairs(s, parallel, by_case);
  rebuild_wall_pairs(s);
  build_incidence(s);
  position_at_build_ = s.particles.position;
  length_at_build_ = s.domain.length;
  wall_at_build_.resize(s.walls.size());
  for (std::size_t w = 0; w < s.walls.size(); ++w) wall_at_build_[w] = s.walls[w].position;
  max_displacement2_ = 0.0;
  needs_rebuild_ = false;
  ++rebuilds_;
}

void reorder(State& s, const std::vector<Index>& order) {
  bool identity = true;
  for (std::size_t i = 0; i < order.size() && identity; ++i) identity = order[i] == i;
  if (identity) return;
  s.particles.permute(order);
  std::vector<Index> index_of(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) index_of[order[i]] = static_cast<Index>(i);
  s.pairs.rekey(index_of, true);
  s.wall_pairs.rekey(index_of, false);
}

void ContactUpdate::rebuild_pairs(State& s, Parallel& parallel, bool by_case) {
  const auto& r = s.particles.radius;
  const auto& roughness = s.particles.roughness;
  std::visit(
      [&](const auto& law) {
        neighbors_.build(s.particles.position, s.domain, max_cutoff_,
                         NeighborList::CutoffsFn([&](Index a, const Index* b, std::size_t n, double* cut) {
                           for (std::size_t i = 0; i < n; ++i)
                             cut[i] =
                                 r[a] + r[b[i]] + law.reach(combined_roughness(roughness[a], roughness[b[i]])) + skin_;
                         }),
                         parallel);
      },
      s.model.normal);
  // The new set gets its keys and history first; its result columns only once the old set is
  // gone (the next force evaluation writes them): the peak holds one set of results, not two.
  ContactSet fresh;
  fresh.keeps_moment = s.pairs.keeps_moment;
  fresh.keeps_response = s.pairs.keeps_response;
  const std::size_t n = neighbors_.size();
  fresh.resize(n, s.model.has_rolling(), false);
  // The keys in case order (only the keys: the history is carried into its slots by key). The
  // list is in key order, so the slots of the keys in key order are the inverse of `order`;
  // they are kept for the next rebuild, whose old set this one is. (Each index list lives only
  // as long as it is needed: the rebuild's peak memory.)
  {
    std::vector<Index> key_slots(n);
    {
      const std::vector<Index> order =
          by_case ? case_order(s, neighbors_.first(), neighbors_.second()) : std::vector<Index>{};
      parallel.for_range(n, 4096, [&](std::size_t begin, std::size_t end) {
        for (std::size_t k = begin; k < end; ++k) {
          const std::size_t from = order.empty() ? k : order[k];
          fresh.first[k] = neighbors_.first()[from];
          fresh.second[k] = neighbors_.second()[from];
          fresh.clear(k);
          key_slots[from] = static_cast<Index>(k);
        }
      });
    }
    {
      std::vector<Index> old_key_slots(key_slots_.size());
      for (std::size_t i = 0; i < key_slots_.size(); ++i)
        old_key_slots[i] = static_cast<Index>(i / kCaseBlock * kCaseBlock + key_slots_[i]);
      fresh.carry_from(s.pairs, &key_slots, &old_key_slots);
    }
    static_assert(kCaseBlock <= 256, "a pair's offset in its block is kept in one byte");
    key_slots_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      key_slots_[i] = static_cast<std::uint8_t>(key_slots[i] - i / kCaseBlock * kCaseBlock);
  }
  s.pairs = std::move(fresh);  // frees the old set
  s.pairs.resize(n, s.model.has_rolling());
  fill_pair_terms(s, parallel);
}

std::vector<Index> case_order(const State& s, const std::vector<Index>& first, const std::vector<Index>& second) {
  const Particles& p = s.particles;
  const std::size_t n = first.size();
  // The law's case of each pair at these positions (a smooth pair, sigma = 0 and reach 0, is
  // case I when touching, else none) as its rank in the order per block: 0 for I, 1 for II, 2
  // for III, 3 out of reach. The tests in the same cascade, without branches (the cases of
  // neighbouring pairs are not predictable).
  std::vector<std::uint8_t> rank(n);
  std::visit(
      [&](const auto& law) {
        for (std::size_t k = 0; k < n; ++k) {
          const Index a = first[k], b = second[k];
          const double sigma = combined_roughness(p.roughness[a], p.roughness[b]);
          const double overlap =
              p.radius[a] + p.radius[b] - s.domain.minimum_image(p.position[a] - p.position[b]).norm();
          const int past_i = !(overlap >= sigma);
          const int past_ii = past_i & !(overlap > 0.0);
          const int past_iii = past_ii & !(overlap > -law.reach(sigma));
          rank[k] = static_cast<std::uint8_t>(past_i + past_ii + past_iii);
        }
      },
      s.model.normal);
  // Per block, each case's pairs in key order: a counting sort on the rank (one pass to count,
  // one to place).
  std::vector<Index> order(n);
  bool identity = true;
  for (std::size_t begin = 0; begin < n; begin += kCaseBlock) {
    const std::size_t end = std::min(n, begin + kCaseBlock);
    std::size_t slot[4] = {0, 0, 0, 0};
    for (std::size_t k = begin; k < end; ++k) ++slot[rank[k]];
    for (std::size_t c = 0, at = begin; c < 4; ++c) {
      const std::size_t count = slot[c];
      slot[c] = at;
      at += count;
    }
    for (std::size_t k = begin; k < end; ++k) {
      const std::size_t to = slot[rank[k]]++;
      identity = identity && to == k;
      order[to] = static_cast<Index>(k);
    }
  }
  if (identity) order.clear();
  return order;
}

void fill_pair_terms(State& s, Parallel& parallel) {
  ContactSet& c = s.pairs;
  c.effective_radius.resize(c.size());
  c.effective_mass.resize(c.size());
  parallel.for_range(c.size(), 4096, [&](std::size_t begin, std::size_t end) {
    const Particles& p = s.particles;
    for (std::size_t k = begin; k < end; ++k) {
      c.effective_radius[k] = effective_radius(p.radius[c.first[k]], p.radius[c.second[k]]);
      c.effective_mass[k] = effective_mass(p.mass[c.first[k]], p.mass[c.second[k]]);
    }
  });
  for (auto& t : c.terms) t.clear();
  std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        if constexpr (!Law::kUsesRoughness) {
          c.all_rough = false;
          c.roughness.clear();
        } else {
          const std::size_t n = c.size();
          c.roughness.resize(n);
          for (int t = 0; t < Law::kPairTerms; ++t) c.terms[t].resize(n);
          bool all_rough = true;
          for (std::size_t i = 0; i < s.particles.size() && all_rough; ++i) all_rough = s.particles.roughness[i] > 0.0;
          c.all_rough = all_rough;
          parallel.for_range(n, 4096, [&](std::size_t begin, std::size_t end) {
            for (std::size_t k = begin; k < end; ++k) {
              const ContactConstants cc = pair_constants(s, c.first[k], c.second[k]);
              const PairGeometry g{cc.roughness, cc.effective_radius,
                                   s.material_pairs[cc.properties].effective_modulus};
              c.roughness[k] = g.roughness;
              law.check_pair(g);
              const auto terms = law.pair_terms(g);
              for (int t = 0; t < Law::kPairTerms; ++t) c.terms[t][k] = terms[t];
            }
          });
        }
      },
      s.model.normal);
}

void ContactUpdate::rebuild_wall_pairs(State& s) const {
  ContactSet fresh;
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  std::vector<Index> p_list, w_list;
  s.incidence.wall_start.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t w = 0; w < s.walls.size(); ++w) {
      const Wall& wall = s.walls[w];
      const double gap = wall.normal_sign * (p.position[i][wall.axis] - wall.position) - p.radius[i];
      if (gap < s.model.reach(combined_roughness(p.roughness[i], wall.roughness)) + skin_) {
        p_list.push_back(static_cast<Index>(i));
        w_list.push_back(static_cast<Index>(w));
      }
    }
    s.incidence.wall_start[i + 1] = static_cast<Index>(p_list.size());
  }
  fresh.resize(p_list.size(), s.model.has_rolling());
  for (std::size_t k = 0; k < p_list.size(); ++k) {
    fresh.first[k] = p_list[k];
    fresh.second[k] = w_list[k];
    fresh.clear(k);
  }
  fresh.carry_from(s.wall_pairs);
  s.wall_pairs = std::move(fresh);
  // The law checks each rough sphere-wall pair as it does sphere pairs (eq. 18's mu range).
  std::visit(
      [&](const auto& law) {
        for (std::size_t k = 0; k < s.wall_pairs.size(); ++k) {
          const ContactConstants cc = wall_constants(s, s.wall_pairs.first[k], s.wall_pairs.second[k]);
          law.check_pair({cc.roughness, cc.effective_radius, s.material_pairs[cc.properties].effective_modulus});
        }
      },
      s.model.normal);
}

void build_incidence(State& s) {
  const std::size_t n = s.particles.size();
  const ContactSet& c = s.pairs;
  Incidence& inc = s.incidence;
  inc.start.assign(n + 1, 0);
  for (std::size_t k = 0; k < c.size(); ++k) {
    ++inc.start[c.first[k] + 1];
    ++inc.start[c.second[k] + 1];
  }
  for (std::size_t p = 0; p < n; ++p) inc.start[p + 1] += inc.start[p];
  inc.entries.resize(2 * c.size());
  std::vector<Index> fill(inc.start.begin(), inc.start.end() - 1);
  for (std::size_t k = 0; k < c.size(); ++k) {
    inc.entries[fill[c.first[k]]++] = static_cast<Index>(2 * k);
    inc.entries[fill[c.second[k]]++] = static_cast<Index>(2 * k + 1);
  }
}

}  // namespace sdem
