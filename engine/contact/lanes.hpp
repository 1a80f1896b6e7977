#pragma once
/// What the force loops share: loads and stores of one lane or simd::kLanes lanes, the gather of
/// sphere records into vectors, and the per-contact records the kernels write
/// (contact/force_loop.hpp).
#include "engine/contact/pair_mixing.hpp"
#include "engine/contact/resolve.hpp"
#include "engine/core/simd.hpp"
#include "engine/core/types.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace sdem::detail {

// Loads and stores of one lane (T = double) or simd::kLanes lanes (T = simd::Real).
template <class T>
inline constexpr int kLanesOf = std::is_same_v<T, double> ? 1 : simd::kLanes;

template <class T>
SDEM_ALWAYS_INLINE T gather(const double* base, const Index* idx, int stride, int offset) noexcept {
  if constexpr (std::is_same_v<T, double>) {
    return base[static_cast<std::size_t>(idx[0]) * stride + offset];
  } else {
    T r;
    for (int i = 0; i < simd::kLanes; ++i) r[i] = base[static_cast<std::size_t>(idx[i]) * stride + offset];
    return r;
  }
}

template <class T>
inline T load(const double* p) noexcept {
  if constexpr (std::is_same_v<T, double>) {
    return *p;
  } else {
    T r;
    std::memcpy(&r, p, sizeof(T));
    return r;
  }
}

template <class T>
inline void store(double* p, const T& v) noexcept {
  if constexpr (std::is_same_v<T, double>)
    *p = v;
  else
    std::memcpy(p, &v, sizeof(T));
}

// Four fields of the spheres idx[0..lanes) from 32-byte records: one load per lane and a 4x4
// transpose (GCC vector shuffles; with 8 lanes, two records per 512-bit vector).
template <class T>
SDEM_ALWAYS_INLINE void gather4(const double* base, const Index* idx, T& a, T& b, T& c, T& d) noexcept {
  if constexpr (std::is_same_v<T, double>) {
    const double* q = base + 4 * static_cast<std::size_t>(idx[0]);
    a = q[0];
    b = q[1];
    c = q[2];
    d = q[3];
  } else if constexpr (simd::kLanes == 8) {
#if defined(SDEM_SIMD_512)
    // Records l and l + 4 in one 512-bit vector (two 256-bit loads joined: vinsertf64x4), then
    // the 4x4 transpose within each half. Joined with __builtin_shufflevector, not the
    // _mm512_insertf64x4 intrinsic: the intrinsic's undefined source operand is GCC 12's
    // "__Y is used uninitialized" wherever it inlines into a kernel.
    using M = simd::Mask;
    auto pair = [&](int l) {
      simd::Record lo, hi;
      std::memcpy(&lo, base + 4 * static_cast<std::size_t>(idx[l]), sizeof lo);
      std::memcpy(&hi, base + 4 * static_cast<std::size_t>(idx[l + 4]), sizeof hi);
      return simd::Real(__builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7));
    };
    const simd::Real r0 = pair(0), r1 = pair(1), r2 = pair(2), r3 = pair(3);
    const simd::Real t0 = __builtin_shuffle(r0, r1, M{0, 8, 2, 10, 4, 12, 6, 14});
    const simd::Real t1 = __builtin_shuffle(r0, r1, M{1, 9, 3, 11, 5, 13, 7, 15});
    const simd::Real t2 = __builtin_shuffle(r2, r3, M{0, 8, 2, 10, 4, 12, 6, 14});
    const simd::Real t3 = __builtin_shuffle(r2, r3, M{1, 9, 3, 11, 5, 13, 7, 15});
    a = __builtin_shuffle(t0, t2, M{0, 1, 8, 9, 4, 5, 12, 13});
    c = __builtin_shuffle(t0, t2, M{2, 3, 10, 11, 6, 7, 14, 15});
    b = __builtin_shuffle(t1, t3, M{0, 1, 8, 9, 4, 5, 12, 13});
    d = __builtin_shuffle(t1, t3, M{2, 3, 10, 11, 6, 7, 14, 15});
#endif
  } else {
    static_assert(sizeof(T) == 4 * sizeof(double));
    using M = simd::Mask;
    simd::Real r0, r1, r2, r3;
    std::memcpy(&r0, base + 4 * static_cast<std::size_t>(idx[0]), sizeof r0);
    std::memcpy(&r1, base + 4 * static_cast<std::size_t>(idx[1]), sizeof r1);
    std::memcpy(&r2, base + 4 * static_cast<std::size_t>(idx[2]), sizeof r2);
    std::memcpy(&r3, base + 4 * static_cast<std::size_t>(idx[3]), sizeof r3);
    const simd::Real t0 = __builtin_shuffle(r0, r1, M{0, 4, 2, 6}), t1 = __builtin_shuffle(r0, r1, M{1, 5, 3, 7});
    const simd::Real t2 = __builtin_shuffle(r2, r3, M{0, 4, 2, 6}), t3 = __builtin_shuffle(r2, r3, M{1, 5, 3, 7});
    a = __builtin_shuffle(t0, t2, M{0, 1, 4, 5});
    c = __builtin_shuffle(t0, t2, M{2, 3, 6, 7});
    b = __builtin_shuffle(t1, t3, M{0, 1, 4, 5});
    d = __builtin_shuffle(t1, t3, M{2, 3, 6, 7});
  }
}

// The inverse of gather4: the records (a[i], b[i], c[i], 0) of the lanes i.
template <class T>
SDEM_ALWAYS_INLINE void scatter4(const T& a, const T& b, const T& c, simd::Record* out) noexcept {
  if constexpr (std::is_same_v<T, double>) {
    out[0] = simd::Record{a, b, c, 0.0};
  } else if constexpr (simd::kLanes == 8) {
#if defined(SDEM_SIMD_512)
    using M = simd::Mask;
    const T d = constant<T>(0.0);
    const T t0 = __builtin_shuffle(a, b, M{0, 8, 2, 10, 4, 12, 6, 14});
    const T t1 = __builtin_shuffle(a, b, M{1, 9, 3, 11, 5, 13, 7, 15});
    const T t2 = __builtin_shuffle(c, d, M{0, 8, 2, 10, 4, 12, 6, 14});
    const T t3 = __builtin_shuffle(c, d, M{1, 9, 3, 11, 5, 13, 7, 15});
    // Records l (low half) and l + 4 (high half) of each vector.
    const T r[4] = {__builtin_shuffle(t0, t2, M{0, 1, 8, 9, 4, 5, 12, 13}),
                    __builtin_shuffle(t1, t3, M{0, 1, 8, 9, 4, 5, 12, 13}),
                    __builtin_shuffle(t0, t2, M{2, 3, 10, 11, 6, 7, 14, 15}),
                    __builtin_shuffle(t1, t3, M{2, 3, 10, 11, 6, 7, 14, 15})};
    for (int l = 0; l < 4; ++l) {
      out[l] = __builtin_shufflevector(r[l], r[l], 0, 1, 2, 3);
      out[l + 4] = __builtin_shufflevector(r[l], r[l], 4, 5, 6, 7);
    }
#endif
  } else {
    static_assert(sizeof(T) == 4 * sizeof(double));
    using M = simd::Mask;
    const T d = constant<T>(0.0);
    const T t0 = __builtin_shuffle(a, b, M{0, 4, 2, 6}), t1 = __builtin_shuffle(a, b, M{1, 5, 3, 7});
    const T t2 = __builtin_shuffle(c, d, M{0, 4, 2, 6}), t3 = __builtin_shuffle(c, d, M{1, 5, 3, 7});
    out[0] = __builtin_shuffle(t0, t2, M{0, 1, 4, 5});
    out[2] = __builtin_shuffle(t0, t2, M{2, 3, 6, 7});
    out[1] = __builtin_shuffle(t1, t3, M{0, 1, 4, 5});
    out[3] = __builtin_shuffle(t1, t3, M{2, 3, 6, 7});
  }
}

template <class T>
inline V3<T> load3(const Vec3Column& c, std::size_t k) noexcept {
  return {load<T>(c.x.data() + k), load<T>(c.y.data() + k), load<T>(c.z.data() + k)};
}
template <class T>
inline void store3(Vec3Column& c, std::size_t k, const V3<T>& v) noexcept {
  store<T>(c.x.data() + k, v.x);
  store<T>(c.y.data() + k, v.y);
  store<T>(c.z.data() + k, v.z);
}

// One field of the pair properties prop[lane] (indices into the table).
template <class T>
SDEM_ALWAYS_INLINE T gather_field(const PairTable& table, const Index* prop,
                                  const double PairProperties::*member) noexcept {
  const double* base = &table[0].effective_modulus;
  constexpr int stride = sizeof(PairProperties) / sizeof(double);
  static_assert(sizeof(PairProperties) % sizeof(double) == 0);
  const int offset = static_cast<int>(&(table[0].*member) - base);
  return gather<T>(base, prop, stride, offset);
}

template <class T>
SDEM_ALWAYS_INLINE PairParams<T> gather_params(const PairTable& table, const Index* prop) noexcept {
  auto field = [&](const double PairProperties::*member) { return gather_field<T>(table, prop, member); };
  return {field(&PairProperties::effective_modulus), field(&PairProperties::effective_shear_modulus),
          field(&PairProperties::friction), field(&PairProperties::damping_ratio),
          field(&PairProperties::rolling_friction)};
}

// Minimum image of a separation d in (-L, L) along a periodic axis (positions are wrapped into
// the cell); L = inv_L = 0 on other axes.
template <class T>
inline T minimum_image(const T& d, double length, double inv_length) noexcept {
  const T t = d * inv_length;
  const T shift = select(t > 0.5, constant<T>(1.0), select(t < -0.5, constant<T>(-1.0), constant<T>(0.0)));
  return d - length * shift;
}

/// The particle data of the pair loop, one 32-byte record per sphere: (x, y, z, r),
/// (vx, vy, vz, m), (wx, wy, wz, 0). One vector load per sphere and lane instead of eleven scalar
/// loads (integrate/velocity_verlet.hpp keeps it current).
struct alignas(32) Quad {
  double v[4];
};

/// What a contact adds to its spheres, kept for the spheres shared by two threads' ranges
/// (integrate/velocity_verlet.hpp, SharedSpheres): force on the first sphere, la x moment and
/// lb x moment (the torques' terms), rolling torque, as (x, y, z, 0) records.
struct alignas(32) ContactRecord {
  simd::Record force, moment_first, moment_second, rolling;
};

/// The pair loop's sums for one sphere, force [N] and torque [N m] as (x, y, z, 0): one cache
/// line per sphere, so that two threads adding to neighbouring spheres never write the same line.
struct alignas(64) SphereSums {
  simd::Record force{}, torque{};
};

}  // namespace sdem::detail
