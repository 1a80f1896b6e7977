#pragma once
/// A minimal SIMD layer for the force loops (GCC/Clang vector extensions). Contact laws are
/// written once, as templates on the number type T: double for single contacts (the `sdem law`
/// command, tests, walls) and simd::Real for kLanes contacts at once in the pair loop. Only
/// IEEE-exact operations are used (+, -, *, /, sqrt, comparisons, selects, and fmadd where a law
/// writes it) and FMA contraction is off, so a contact gets the same bits whichever path computes it.
#include <cmath>
#include <cstdint>
#include <type_traits>
#if defined(__AVX__)
#include <immintrin.h>
#endif

/// Force inlining of the small templates of the force loop (GCC/Clang).
#define SDEM_ALWAYS_INLINE __attribute__((always_inline)) inline

namespace sdem::simd {

/// Lanes per vector: 8 where the build targets AVX-512 (unless SDEM_SIMD_256 is defined), 4
/// otherwise. Lanes never mix, so the bits do not depend on the width (tests/engine/test_golden.cpp).
#if defined(__AVX512F__) && !defined(SDEM_SIMD_256)
#define SDEM_SIMD_512 1
inline constexpr int kLanes = 8;
#else
inline constexpr int kLanes = 4;
#endif
using Real = double __attribute__((vector_size(kLanes * sizeof(double))));
using Mask = std::int64_t __attribute__((vector_size(kLanes * sizeof(double))));
/// One sphere's 32-byte record of four doubles (x, y, z, 0): a force or torque accumulator of the
/// one-thread pair loop, added to with one vector load, add and store.
using Record = double __attribute__((vector_size(4 * sizeof(double))));
using RecordMask = std::int64_t __attribute__((vector_size(4 * sizeof(double))));

inline Real splat(double x) noexcept { return Real{} + x; }
inline Real sqrt(Real a) noexcept {
  Real r;
  for (int i = 0; i < kLanes; ++i) r[i] = std::sqrt(a[i]);
  return r;
}
inline Real select(Mask m, Real a, Real b) noexcept { return m ? a : b; }
inline Real abs(Real a) noexcept { return a < 0.0 ? -a : a; }
inline Real max(Real a, Real b) noexcept { return a > b ? a : b; }
inline Real min(Real a, Real b) noexcept { return a < b ? a : b; }
/// Whether any lane of m is set: one test instruction (vptest) where AVX is available. Used only
/// to skip work whose result every lane would discard, so the bits do not depend on it.
inline bool any(Mask m) noexcept {
#if defined(SDEM_SIMD_512)
  const __m512i v = reinterpret_cast<__m512i>(m);
  return _mm512_test_epi64_mask(v, v) != 0;
#elif defined(__AVX__)
  const __m256i v = reinterpret_cast<__m256i>(m);
  return !_mm256_testz_si256(v, v);
#else
  std::int64_t acc = 0;
  for (int i = 0; i < kLanes; ++i) acc |= m[i];
  return acc != 0;
#endif
}
/// a * b + c rounded once (fused multiply-add): one instruction where the build targets FMA
/// (__FMA__), else the C library's correctly rounded fma per lane (slower, the same bits). So a
/// law that writes it gets the same bits in every build, as with the other operations here.
inline Real fmadd(Real a, Real b, Real c) noexcept {
#if defined(__FMA__) && defined(SDEM_SIMD_512)
  return reinterpret_cast<Real>(
      _mm512_fmadd_pd(reinterpret_cast<__m512d>(a), reinterpret_cast<__m512d>(b), reinterpret_cast<__m512d>(c)));
#elif defined(__FMA__)
  return reinterpret_cast<Real>(
      _mm256_fmadd_pd(reinterpret_cast<__m256d>(a), reinterpret_cast<__m256d>(b), reinterpret_cast<__m256d>(c)));
#else
  Real r;
  for (int i = 0; i < kLanes; ++i) r[i] = std::fma(a[i], b[i], c[i]);
  return r;
#endif
}
/// floor or nearbyint (the current rounding mode) of each lane of a record: exact operations,
/// the same results as std::floor and std::nearbyint, one instruction where AVX is available.
enum class Rounding { down, nearest };
template <Rounding kMode>
inline Record round_lanes(Record a) noexcept {
#if defined(__AVX__)
  constexpr int mode = (kMode == Rounding::down ? _MM_FROUND_TO_NEG_INF : _MM_FROUND_CUR_DIRECTION) | _MM_FROUND_NO_EXC;
  return reinterpret_cast<Record>(_mm256_round_pd(reinterpret_cast<__m256d>(a), mode));
#else
  for (int i = 0; i < 4; ++i) a[i] = kMode == Rounding::down ? std::floor(a[i]) : std::nearbyint(a[i]);
  return a;
#endif
}
/// The lanes of m as bits (lane i: bit i): one instruction where AVX is available.
inline unsigned lane_bits(RecordMask m) noexcept {
#if defined(__AVX__)
  return static_cast<unsigned>(_mm256_movemask_pd(reinterpret_cast<__m256d>(m)));
#else
  unsigned bits = 0;
  for (int i = 0; i < 4; ++i) bits |= (m[i] != 0 ? 1u : 0u) << i;
  return bits;
#endif
}
/// a[i[lane]] for every lane.
inline Real gather(const double* a, Mask i) noexcept {
  Real r;
  for (int l = 0; l < kLanes; ++l) r[l] = a[i[l]];
  return r;
}

}  // namespace sdem::simd

namespace sdem {

/// Scalar counterparts with the same names, so that templated law code reads the same for both.
inline double select(bool m, double a, double b) noexcept { return m ? a : b; }
inline simd::Real select(simd::Mask m, simd::Real a, simd::Real b) noexcept { return m ? a : b; }
inline double vmax(double a, double b) noexcept { return a > b ? a : b; }
inline simd::Real vmax(simd::Real a, simd::Real b) noexcept { return simd::max(a, b); }
inline double vmin(double a, double b) noexcept { return a < b ? a : b; }
inline simd::Real vmin(simd::Real a, simd::Real b) noexcept { return simd::min(a, b); }
inline double vsqrt(double a) noexcept { return std::sqrt(a); }
/// a * b + c rounded once (simd::fmadd): one instruction with FMA, else the C library's fma.
inline double fmadd(double a, double b, double c) noexcept { return std::fma(a, b, c); }
using simd::fmadd;
inline bool any(bool m) noexcept { return m; }
using simd::any;
inline simd::Real vsqrt(simd::Real a) noexcept { return simd::sqrt(a); }

/// A constant of type T.
template <class T>
inline T constant(double x) noexcept {
  if constexpr (std::is_same_v<T, double>)
    return x;
  else
    return simd::splat(x);
}

/// A 3-vector of T (double or simd::Real), for the templated contact code.
template <class T>
struct V3 {
  T x, y, z;
  friend V3 operator+(const V3& a, const V3& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  friend V3 operator-(const V3& a, const V3& b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  friend V3 operator-(const V3& a) noexcept { return {-a.x, -a.y, -a.z}; }
  friend V3 operator*(const T& s, const V3& a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
  friend V3 operator*(const V3& a, const T& s) noexcept { return {s * a.x, s * a.y, s * a.z}; }
  V3& operator+=(const V3& b) noexcept {
    x += b.x;
    y += b.y;
    z += b.z;
    return *this;
  }
  T dot(const V3& b) const noexcept { return x * b.x + y * b.y + z * b.z; }
  T squared_norm() const noexcept { return x * x + y * y + z * z; }
  V3 cross(const V3& b) const noexcept { return {y * b.z - z * b.y, z * b.x - x * b.z, x * b.y - y * b.x}; }
  static V3 zero() noexcept { return {constant<T>(0.0), constant<T>(0.0), constant<T>(0.0)}; }
};

template <class M, class T>
inline V3<T> select(const M& m, const V3<T>& a, const V3<T>& b) noexcept {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

}  // namespace sdem
