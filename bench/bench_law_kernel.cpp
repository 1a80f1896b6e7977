// The normal laws' arithmetic alone, and what this core gives for it: how far the rough law's
// cost is from its compute limit (docs/notes/performance-journal.md, "Issue 15, fourth part").
//
// 1. Hertz and rough-gw `evaluate` at simd::kLanes lanes on kinematics that stay in L1 (256
//    vectors, repeated): ns per contact of the law itself, without gathers, history or scatter.
//    The overlaps follow the settled rough packing's mix of cases (45 % case I, 22 % II, 11 %
//    III, 22 % out of reach), once mixed at random in every vector and once ordered by case as
//    the pair list holds them (contact_update.hpp, case_order): the rough law skips the
//    arithmetic of the cases none of a vector's lanes is in.
// 2. Throughput of this core for the operations the law is made of, at the same vector width:
//    independent multiplies, adds, divisions and square roots (8 chains each).
// Usage: bench_law_kernel [repeats=20000]
#include "engine/contact/hertz.hpp"
#include "engine/contact/rough_gw.hpp"
#include "engine/core/simd.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

namespace {

using sdem::simd::Real;
using Clock = std::chrono::steady_clock;

constexpr int kVectors = 256;

template <class Law>
double law_ns_per_contact(const Law& law, const std::vector<sdem::NormalKinematicsT<Real>>& k, int repeats) {
  Real sink = sdem::constant<Real>(0.0);
  const auto t0 = Clock::now();
  for (int r = 0; r < repeats; ++r) {
    for (const auto& kin : k) {
      const sdem::NormalResultT<Real> out = law.evaluate(kin);
      sink += out.force + out.stiffness + out.contact_radius + out.regime;
    }
    asm volatile("" : "+x"(sink));  // keeps every repeat
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  double total = 0.0;
  for (int i = 0; i < sdem::simd::kLanes; ++i) total += sink[i];
  if (total == 1.2345) std::printf("#");
  return s * 1e9 / (static_cast<double>(repeats) * k.size() * sdem::simd::kLanes);
}

// ns per vector operation of `op` with 8 independent chains (throughput, not latency).
template <class Op>
double op_ns(Op op, long count) {
  Real a[8];
  for (int j = 0; j < 8; ++j) a[j] = sdem::constant<Real>(1.0 + 0.01 * j);
  const auto t0 = Clock::now();
  for (long i = 0; i < count; ++i) {
    for (int j = 0; j < 8; ++j) a[j] = op(a[j]);
    asm volatile("" : "+x"(a[0]), "+x"(a[1]), "+x"(a[2]), "+x"(a[3]), "+x"(a[4]), "+x"(a[5]), "+x"(a[6]), "+x"(a[7]));
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  double total = 0.0;
  for (int j = 0; j < 8; ++j) total += a[j][0];
  if (total == 1.2345) std::printf("#");
  return s * 1e9 / (static_cast<double>(count) * 8);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 20000;
  const double radius = 0.005, sigma = 0.005 * radius * 1.41421356;  // sigma_r 0.005, eq. 8
  const sdem::PairGeometry g{sigma, 0.5 * radius, 5e9 / (2.0 * (1.0 - 0.09))};
  sdem::RoughGwParams params;
  params.mu = 10.0;
  const sdem::RoughGwNormal rough(params);
  const sdem::HertzNormal hertz;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<sdem::NormalKinematicsT<Real>> rough_k(kVectors), hertz_k(kVectors), sorted_k(kVectors);
  std::vector<double> gaps(kVectors * sdem::simd::kLanes);
  for (double& ap : gaps) {
    const double c = u01(rng);
    ap = c < 0.45   ? 1.0 + 20.0 * u01(rng)   // case I
         : c < 0.67 ? u01(rng)                // case II
         : c < 0.78 ? -3.0 * u01(rng)         // case III
                    : -3.0 - 1.0 - u01(rng);  // out of reach (as the force loop hands it)
  }
  // The same contacts ordered by case (I, II, III, then out of reach), as the pair list holds
  // them within its blocks.
  std::vector<double> sorted_gaps = gaps;
  auto case_of = [](double ap) { return ap >= 1.0 ? 0 : ap > 0.0 ? 1 : ap > -3.0 ? 2 : 3; };
  std::stable_sort(sorted_gaps.begin(), sorted_gaps.end(), [&](double a, double b) { return case_of(a) < case_of(b); });
  for (int v = 0; v < kVectors; ++v) {
    for (int i = 0; i < sdem::simd::kLanes; ++i) {
      const double ap = gaps[v * sdem::simd::kLanes + i];
      const sdem::NormalKinematics r = sdem::kinematics(rough, g, ap * sigma);
      const sdem::NormalKinematics h =
          sdem::kinematics(hertz, {0.0, g.effective_radius, g.effective_modulus}, ap > 0.0 ? ap * sigma : -1e-9);
      auto put = [&](sdem::NormalKinematicsT<Real>& to, const sdem::NormalKinematics& from) {
        to.overlap[i] = from.overlap;
        to.effective_radius[i] = from.effective_radius;
        to.effective_modulus[i] = from.effective_modulus;
        to.half_compliance[i] = from.half_compliance;
        to.roughness[i] = from.roughness;
        for (int t = 0; t < sdem::kMaxPairTerms; ++t) to.terms[t][i] = from.terms[t];
        to.all_rough = from.all_rough;
      };
      put(rough_k[v], r);
      put(hertz_k[v], h);
      put(sorted_k[v], sdem::kinematics(rough, g, sorted_gaps[v * sdem::simd::kLanes + i] * sigma));
    }
  }
  std::vector<double> th, tr, ts, tmul, tadd, tdiv, tsqrt;
  const long ops = 2000000;
  const Real m = sdem::constant<Real>(0.999999), d = sdem::constant<Real>(1.000001);
  for (int round = 0; round < 7; ++round) {
    th.push_back(law_ns_per_contact(hertz, hertz_k, repeats));
    // As the pair loop runs it (RoughGwNormal::for_pair_loop: the view for one set of polynomials).
    rough.for_pair_loop(true, [&](const auto& view) {
      tr.push_back(law_ns_per_contact(view, rough_k, repeats));
      ts.push_back(law_ns_per_contact(view, sorted_k, repeats));
    });
    tmul.push_back(op_ns([&](const Real& x) { return x * m; }, ops));
    tadd.push_back(op_ns([&](const Real& x) { return x + m; }, ops));
    tdiv.push_back(op_ns([&](const Real& x) { return x / d; }, ops / 4));
    tsqrt.push_back(op_ns([&](const Real& x) { return sdem::vsqrt(x); }, ops / 4));
    std::printf(
        "round %d: hertz %.2f, rough-gw %.2f, ordered by case %.2f ns per contact; mul %.3f, add %.3f, div %.3f, sqrt "
        "%.3f ns per vector\n",
        round + 1, th.back(), tr.back(), ts.back(), tmul.back(), tadd.back(), tdiv.back(), tsqrt.back());
  }
  std::printf("lanes %d\n", sdem::simd::kLanes);
  std::printf("median ns per contact: hertz %.2f, rough-gw %.2f (ordered by case %.2f), difference %.2f\n", median(th),
              median(tr), median(ts), median(tr) - median(th));
  std::printf("median ns per vector operation: mul %.3f, add %.3f, div %.3f, sqrt %.3f\n", median(tmul), median(tadd),
              median(tdiv), median(tsqrt));
}
