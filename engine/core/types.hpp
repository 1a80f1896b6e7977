#pragma once
/// Basic numeric types of the engine. All quantities are SI: m, kg, s, N, Pa, rad.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

namespace sdem {

using Vec3 = Eigen::Vector3d;  ///< a 3-vector (position [m], velocity [m/s], force [N], ...)
using Mat3 = Eigen::Matrix3d;  ///< a 3x3 tensor (stress [Pa], ...)
using Index = std::uint32_t;   ///< particle, contact and wall indices

inline constexpr double kPi = 3.14159265358979323846;

/// std::allocator, but every block starts on a cache line (64 bytes). The force loop loads and
/// stores the contact columns 8 doubles (64 bytes) at a time from contact k, k a multiple of 8:
/// from a line's start each is one line, where glibc's blocks (16 bytes past a line for large
/// ones) made every such access two. The threads' ranges of contacts are cut at multiples of 8
/// as well, so no line of a column of doubles is written by two threads.
///
/// The block is an ordinary one 64 bytes larger, its start kept in the word before the data: the
/// aligned operator new (glibc's memalign) took 0.6-0.9 MB more peak memory on the benchmark
/// packings with rebuilds, where the old and new contact sets are alive together.
template <class T>
struct LineAllocator {
  using value_type = T;
  static constexpr std::size_t kLine = 64;
  static_assert(alignof(T) <= kLine);
  LineAllocator() noexcept = default;
  template <class U>
  LineAllocator(const LineAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > (static_cast<std::size_t>(-1) - kLine) / sizeof(T)) throw std::bad_array_new_length();
    static_assert(__STDCPP_DEFAULT_NEW_ALIGNMENT__ >= sizeof(void*) && kLine % sizeof(void*) == 0);
    char* const block = static_cast<char*>(::operator new(n * sizeof(T) + kLine));
    // The first line start past the block's start: 16 to 64 bytes in, room for the word.
    char* const data = block + (kLine - reinterpret_cast<std::uintptr_t>(block) % kLine);
    reinterpret_cast<char**>(data)[-1] = block;
    return reinterpret_cast<T*>(data);
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(reinterpret_cast<char**>(p)[-1]); }
  template <class U>
  bool operator==(const LineAllocator<U>&) const noexcept {
    return true;
  }
};

/// A std::vector whose data starts on a cache line (LineAllocator): the contact columns.
template <class T>
using LineVector = std::vector<T, LineAllocator<T>>;

}  // namespace sdem
