#include "engine/contact/contact_set.hpp"

#include <algorithm>
#include <type_traits>

namespace sdem {

namespace {

template <class T, class A>
void permute(std::vector<T, A>& v, const std::vector<Index>& order) {
  if (v.empty()) return;
  std::vector<T, A> out(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) out[i] = v[order[i]];
  v = std::move(out);
}

void permute(Vec3Column& c, const std::vector<Index>& order) {
  permute(c.x, order);
  permute(c.y, order);
  permute(c.z, order);
}

}  // namespace

std::size_t ContactSet::active() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(regime.begin(), regime.end(), [](ContactCase c) { return c != ContactCase::none; }));
}

void ContactSet::resize(std::size_t n, bool with_rolling, bool with_results) {
  first.resize(n);
  second.resize(n);
  for_each_state([&](auto& column, PairOrientation, ColumnKind kind) {
    const bool rolling_column =
        static_cast<const void*>(&column) == &rolling || static_cast<const void*>(&column) == &rolling_torque;
    if (kind == ColumnKind::result && !with_results) return;
    if (static_cast<const void*>(&column) == &moment && !keeps_moment) return;
    const bool response_column =
        static_cast<const void*>(&column) == &stiffness || static_cast<const void*>(&column) == &damping;
    if (response_column && !keeps_response) return;
    column.resize(rolling_column && !with_rolling ? 0 : n);  // without rolling they stay empty
  });
}

void ContactSet::keep_columns(bool response) {
  keeps_moment = false;
  keeps_response = response;
  auto fit = [n = size()](auto& column, bool kept) {
    if (!kept)
      column = std::decay_t<decltype(column)>{};
    else if (column.size() != n)
      column.resize(n);
  };
  fit(moment, false);
  fit(stiffness, response);
  fit(damping, response);
}

void ContactSet::drop_results() {
  for_each_state([](auto& column, PairOrientation, ColumnKind kind) {
    if (kind == ColumnKind::result) column = std::decay_t<decltype(column)>{};
  });
  effective_radius = {};
  effective_mass = {};
  roughness = {};
  for (auto& t : terms) t = {};
}

void ContactSet::clear(std::size_t k) {
  for_each_state([k](auto& column, PairOrientation, ColumnKind) {
    if (column.size() <= k) return;
    using C = std::decay_t<decltype(column)>;
    if constexpr (std::is_same_v<C, Vec3Column>)
      column.set(k, Vec3::Zero());
    else
      column[k] = typename C::value_type{};  // 0, or ContactCase::none
  });
}

namespace {

// The slots of `set` in key order. Sphere pairs are sorted by key except within the blocks that
// case_order permuted, where they form a few ascending runs (one per case): those are merged
// block by block, linear in the size. Any other order is sorted outright (the result is the same).
std::vector<Index> key_order(const ContactSet& set, std::size_t block) {
  const std::size_t n = set.size();
  auto less = [&](Index i, Index j) {
    return set.first[i] < set.first[j] || (set.first[i] == set.first[j] && set.second[i] < set.second[j]);
  };
  std::vector<Index> order(n), merged(std::min(n, block));
  for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<Index>(k);
  for (std::size_t begin = 0; begin < n; begin += block) {
    const std::size_t end = std::min(n, begin + block);
    Index* const o = order.data();
    std::size_t run = begin;  // the start of the current run; [begin, run) is merged
    for (std::size_t k = begin + 1; k <= end; ++k) {
      if (k < end && !less(o[k], o[k - 1])) continue;
      if (run > begin) {  // merge [begin, run) and [run, k) through the buffer
        std::merge(o + begin, o + run, o + run, o + k, merged.data(), less);
        std::copy(merged.data(), merged.data() + (k - begin), o + begin);
      }
      run = k;
    }
  }
  if (!std::is_sorted(order.begin(), order.end(), less)) std::stable_sort(order.begin(), order.end(), less);
  return order;
}

// Whether slots lists the slots of `set` in key order: as many, each in range, the keys along it
// strictly ascending (so no slot twice).
bool lists_key_order(const ContactSet& set, const std::vector<Index>& slots) {
  const std::size_t n = set.size();
  if (slots.size() != n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (slots[i] >= n) return false;
    if (i == 0) continue;
    const Index p = slots[i - 1], q = slots[i];
    if (!(set.first[p] < set.first[q] || (set.first[p] == set.first[q] && set.second[p] < set.second[q]))) return false;
  }
  return true;
}

}  // namespace

void ContactSet::carry_from(ContactSet& old, const std::vector<Index>* key_slots,
                            const std::vector<Index>* old_key_slots) {
  const std::vector<Index> to = key_slots != nullptr ? std::vector<Index>{} : key_order(*this, kCaseBlock);
  const std::vector<Index>& to_keys = key_slots != nullptr ? *key_slots : to;
  const bool hint = old_key_slots != nullptr && lists_key_order(old, *old_key_slots);
  const std::vector<Index> found = hint ? std::vector<Index>{} : key_order(old, kCaseBlock);
  const std::vector<Index>& from = hint ? *old_key_slots : found;
  auto less = [](const ContactSet& x, Index i, const ContactSet& y, Index j) {
    return x.first[i] < y.first[j] || (x.first[i] == y.first[j] && x.second[i] < y.second[j]);
  };
  std::size_t j = 0;  // position in `from`
  for (const Index k : to_keys) {
    while (j < from.size() && less(old, from[j], *this, k)) ++j;
    if (j == from.size()) break;
    const Index i = from[j];
    if (old.first[i] == first[k] && old.second[i] == second[k]) {
      for_each_state(*this, old, [&](auto& col_to, const auto& col_from, PairOrientation, ColumnKind kind) {
        if (kind != ColumnKind::history || col_from.empty() || col_to.empty()) return;
        if constexpr (std::is_same_v<std::decay_t<decltype(col_to)>, Vec3Column>)
          col_to.set(k, col_from[i]);
        else
          col_to[k] = col_from[i];
      });
    }
  }
}

void ContactSet::rekey(const std::vector<Index>& index_of, bool pairs) {
  const std::size_t n = size();
  for (std::size_t k = 0; k < n; ++k) {
    Index a = index_of[first[k]];
    Index b = pairs ? index_of[second[k]] : second[k];
    if (pairs && a > b) {
      std::swap(a, b);
      for_each_state([k](auto& column, PairOrientation o, ColumnKind) {
        if constexpr (std::is_same_v<std::decay_t<decltype(column)>, Vec3Column>) {
          if (o == PairOrientation::flips && !column.empty()) column.set(k, -column[k]);
        }
      });
    }
    first[k] = a;
    second[k] = b;
  }
  std::vector<Index> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<Index>(k);
  std::sort(order.begin(), order.end(),
            [&](Index i, Index j) { return first[i] < first[j] || (first[i] == first[j] && second[i] < second[j]); });
  permute(first, order);
  permute(second, order);
  for_each_state([&](auto& column, PairOrientation, ColumnKind) { permute(column, order); });
}

}  // namespace sdem
