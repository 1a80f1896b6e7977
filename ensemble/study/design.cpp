#include "ensemble/study/design.hpp"

#include "ensemble/io/random_stream.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace sdem {
namespace {

constexpr int kBits = 32;  // binary digits of each Sobol' coordinate

// Joe & Kuo's direction numbers (new-joe-kuo-6.21201, dimensions 2 to 21; the first dimension is
// the van der Corput sequence): the degree s of the primitive polynomial, its inner coefficients
// a (bits, highest power first), and the initial m_1 ... m_s. Joe, S. & Kuo, F. Y. (2008),
// "Constructing Sobol sequences with better two-dimensional projections", SIAM J. Sci. Comput.
// 30, 2635-2654; the table as published at web.maths.unsw.edu.au/~fkuo/sobol/. Checked point for
// point against scipy.stats.qmc.Sobol (tests/ensemble/test_design.cpp).
struct Direction {
  int s, a;
  std::array<std::uint32_t, 7> m;
};
constexpr Direction kJoeKuo[kMaxSobolDimensions - 1] = {
    {1, 0, {1}},
    {2, 1, {1, 3}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},
    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
    {5, 11, {1, 1, 5, 1, 1}},
    {5, 13, {1, 1, 1, 3, 11}},
    {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}},
    {6, 13, {1, 1, 1, 15, 21, 21}},
    {6, 16, {1, 3, 1, 13, 27, 49}},
    {6, 19, {1, 1, 1, 15, 7, 5}},
    {6, 22, {1, 3, 1, 15, 13, 25}},
    {6, 25, {1, 1, 5, 5, 19, 61}},
    {7, 1, {1, 3, 7, 11, 23, 15, 103}},
    {7, 4, {1, 3, 7, 13, 13, 15, 69}},
};

// The direction integers V_k (k = 0 .. kBits-1) of dimension j, V_k = m_k 2^(kBits-1-k).
std::array<std::uint32_t, kBits> directions(int j) {
  std::array<std::uint32_t, kBits> v{};
  if (j == 0) {
    for (int k = 0; k < kBits; ++k) v[k] = 1u << (kBits - 1 - k);
    return v;
  }
  const Direction& d = kJoeKuo[j - 1];
  for (int k = 0; k < d.s; ++k) v[k] = d.m[k] << (kBits - 1 - k);
  for (int k = d.s; k < kBits; ++k) {
    std::uint32_t x = v[k - d.s] ^ (v[k - d.s] >> d.s);
    for (int i = 1; i < d.s; ++i)
      if ((d.a >> (d.s - 1 - i)) & 1) x ^= v[k - i];
    v[k] = x;
  }
  return v;
}

// Matoušek's linear matrix scramble of one dimension's directions: digit t of each V_k (t = 0
// the most significant) becomes the parity of row t of a random lower-triangular binary matrix
// with unit diagonal times V_k's digits. The matrix is nonsingular, so nets stay nets.
void scramble_directions(std::array<std::uint32_t, kBits>& v, RandomStream& rs) {
  std::array<std::uint32_t, kBits> row{};
  for (int t = 0; t < kBits; ++t) {
    const std::uint32_t below = t == 0 ? 0u : static_cast<std::uint32_t>(rs.bits()) & ~(~0u >> t);  // columns < t
    row[t] = below | (1u << (kBits - 1 - t));
  }
  for (std::uint32_t& vk : v) {
    std::uint32_t out = 0;
    for (int t = 0; t < kBits; ++t)
      if (__builtin_parity(row[t] & vk)) out |= 1u << (kBits - 1 - t);
    vk = out;
  }
}

double radical_inverse(std::uint64_t i, unsigned base) {
  double x = 0.0, f = 1.0 / base;
  for (; i > 0; i /= base, f /= base) x += static_cast<double>(i % base) * f;
  return x;
}

constexpr unsigned kPrimes[] = {2,  3,  5,  7,  11, 13, 17, 19, 23, 29,  31,  37,  41,  43,  47,  53,
                                59, 61, 67, 71, 73, 79, 83, 89, 97, 101, 103, 107, 109, 113, 127, 131};

}  // namespace

std::string design_kind_name(Design::Kind kind) {
  switch (kind) {
    case Design::Kind::points:
      return "points";
    case Design::Kind::sobol:
      return "sobol";
    case Design::Kind::halton:
      return "halton";
    case Design::Kind::latin_hypercube:
      return "latin-hypercube";
  }
  return "points";
}

std::vector<double> sobol_points(int n, int d, bool scramble, std::uint64_t seed) {
  std::vector<double> out(static_cast<std::size_t>(n) * d);
  RandomStream rs(seed, 0u, 0u, StreamId::design);
  for (int j = 0; j < d; ++j) {
    std::array<std::uint32_t, kBits> v = directions(j);
    std::uint32_t shift = 0;
    if (scramble) {
      scramble_directions(v, rs);
      shift = static_cast<std::uint32_t>(rs.bits());
    }
    std::uint32_t x = 0;  // Gray-code order: x_{i+1} = x_i ^ V_{c(i)}, c(i) the lowest zero bit of i
    for (int i = 0; i < n; ++i) {
      out[static_cast<std::size_t>(i) * d + j] = std::ldexp(static_cast<double>(x ^ shift), -kBits);
      x ^= v[__builtin_ctz(~static_cast<unsigned>(i))];
    }
  }
  return out;
}

std::vector<double> halton_points(int n, int d) {
  std::vector<double> out(static_cast<std::size_t>(n) * d);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) out[static_cast<std::size_t>(i) * d + j] = radical_inverse(i, kPrimes[j]);
  return out;
}

std::vector<double> latin_hypercube_points(int n, int d, std::uint64_t seed) {
  std::vector<double> out(static_cast<std::size_t>(n) * d);
  RandomStream rs(seed, 1u, 0u, StreamId::design);
  std::vector<int> strata(n);
  for (int j = 0; j < d; ++j) {
    std::iota(strata.begin(), strata.end(), 0);
    for (int k = n - 1; k > 0; --k)  // Fisher-Yates
      std::swap(strata[k], strata[std::min(k, static_cast<int>(rs.uniform() * (k + 1)))]);
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i) * d + j] = (strata[i] + rs.uniform()) / n;
  }
  return out;
}

std::vector<nlohmann::json> design_points(const Design& design, std::uint64_t seed) {
  if (design.kind == Design::Kind::points) return design.table;
  const int n = design.points, d = static_cast<int>(design.ranges.size());
  const std::vector<double> unit = design.kind == Design::Kind::sobol    ? sobol_points(n, d, design.scramble, seed)
                                   : design.kind == Design::Kind::halton ? halton_points(n, d)
                                                                         : latin_hypercube_points(n, d, seed);
  std::vector<nlohmann::json> out;
  for (int i = 0; i < n; ++i) {
    nlohmann::json p = nlohmann::json::object();
    for (int j = 0; j < d; ++j) {
      const DesignRange& r = design.ranges[j];
      const double u = unit[static_cast<std::size_t>(i) * d + j];
      p[r.path] =
          r.log ? std::exp(std::log(r.low) + u * (std::log(r.high) - std::log(r.low))) : r.low + u * (r.high - r.low);
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace sdem
