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
template <class T>
struct LineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlign{64};
  LineAllocator() noexcept = default;
  template <class U>
  LineAllocator(const LineAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlign)); }
  void deallocate(T* p, std::size_t n) noexcept { ::operator delete(p, n * sizeof(T), kAlign); }
  template <class U>
  bool operator==(const LineAllocator<U>&) const noexcept {
    return true;
  }
};

/// A std::vector whose data starts on a cache line (LineAllocator): the contact columns.
template <class T>
using LineVector = std::vector<T, LineAllocator<T>>;

}  // namespace sdem
