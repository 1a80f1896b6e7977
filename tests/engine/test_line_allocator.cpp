// The contact columns' allocator (engine/core/types.hpp, LineAllocator): every block's data
// starts on a 64-byte line, whatever the size and whatever glibc hands out (small blocks from the
// heap, large ones mmap'ed), and the vector operations the contact sets use keep their values.
// The sanitizer build checks that each block is freed as the one allocated.
#include "engine/contact/contact_set.hpp"
#include "engine/core/types.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

using namespace sdem;

namespace {

bool on_line(const void* p) { return reinterpret_cast<std::uintptr_t>(p) % 64 == 0; }

}  // namespace

TEST_CASE("LineVector data starts on a cache line and behaves as a std::vector", "[contact][memory]") {
  // Sizes on both sides of glibc's mmap threshold (128 KiB), odd ones, and blocks alive together
  // so that the heap hands out every offset.
  std::vector<LineVector<double>> held;
  for (std::size_t n : {1u, 3u, 7u, 8u, 9u, 100u, 4097u, 16384u, 16385u, 200000u}) {
    INFO(n << " doubles");
    LineVector<double> v(n);
    REQUIRE(on_line(v.data()));
    for (std::size_t k = 0; k < n; ++k) v[k] = static_cast<double>(k) + 0.5;
    LineVector<double> copy = v;
    REQUIRE(on_line(copy.data()));
    REQUIRE(copy == v);
    v.resize(2 * n + 1, -1.0);  // grows: a new block, the values moved
    REQUIRE(on_line(v.data()));
    bool kept = true;
    for (std::size_t k = 0; k < n; ++k) kept = kept && v[k] == static_cast<double>(k) + 0.5;
    REQUIRE(kept);
    REQUIRE(v.back() == -1.0);
    LineVector<double> moved = std::move(v);
    REQUIRE(on_line(moved.data()));
    held.push_back(std::move(copy));
  }
  for (const auto& v : held) REQUIRE(on_line(v.data()));
  // The other element types of a contact set.
  LineVector<Index> keys(33, 7u);
  LineVector<ContactCase> cases(65, ContactCase::none);
  REQUIRE(on_line(keys.data()));
  REQUIRE(on_line(cases.data()));
}

TEST_CASE("A contact set's columns start on cache lines after resizing and renumbering", "[contact][memory]") {
  ContactSet s;
  s.first = {0, 1, 2, 3, 4};
  s.second = {5, 6, 7, 8, 9};
  s.resize(5, true);
  // Renumbered particles (p -> 9 - p): every pair flips and the set is sorted again, each
  // column permuted into a new block.
  std::vector<Index> index_of(10);
  for (Index p = 0; p < 10; ++p) index_of[p] = 9 - p;
  s.rekey(index_of, true);
  REQUIRE(s.first == LineVector<Index>{0, 1, 2, 3, 4});
  REQUIRE(s.second == LineVector<Index>{5, 6, 7, 8, 9});
  s.for_each_state([](auto& column, PairOrientation, ColumnKind) {
    REQUIRE(column.size() == 5);
    if constexpr (std::is_same_v<std::decay_t<decltype(column)>, Vec3Column>) {
      REQUIRE(on_line(column.x.data()));
      REQUIRE(on_line(column.y.data()));
      REQUIRE(on_line(column.z.data()));
    } else {
      REQUIRE(on_line(column.data()));
    }
  });
  REQUIRE(on_line(s.first.data()));
  REQUIRE(on_line(s.second.data()));
}
