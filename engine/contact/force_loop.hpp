#pragma once
/// The force loops: sphere-sphere contacts (kLanes at a time, SIMD) and sphere-wall contacts,
/// over plain arrays. They name no law: the normal and rolling laws are template parameters
/// (contact/laws.hpp dispatches once per loop) and every per-contact step is detail::resolve.
#include "engine/contact/contact_set.hpp"
#include "engine/contact/lanes.hpp"
#include "engine/contact/pair_mixing.hpp"
#include "engine/contact/resolve.hpp"
#include "engine/core/simd.hpp"
#include "engine/core/types.hpp"
#include "engine/walls/wall.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace sdem::detail {
/// Sphere-sphere contacts [begin, end) of one ContactSet.
struct PairKernel {
  const double* qx;  // Quad records as doubles, stride 4: (x, y, z, r), (v, m), (w, 0)
  const double* qv;
  const double* qw;
  const Index* material;
  Vec3 length;      // periodic lengths, 0 on other axes
  Vec3 inv_length;  // 1/L, 0 on other axes
  Vec3 strain_rate;
  const PairTable* table;
  double dt;
  ContactSet* c;
  // Direct accumulation: forces and torques are added to the spheres' records (x, y, z, 0) here,
  // in contact order. With several threads, each runs its own range of contacts; a sphere with
  // contacts in two ranges gets the terms of its contacts in the later range (shared_side bit 0:
  // the first sphere's, bit 1: the second's) from the contacts' records instead, added in
  // contact order afterwards: the same additions in the same order for any number of threads,
  // the same bits (integrate/velocity_verlet.hpp, SharedSpheres).
  SphereSums* sums;
  const std::uint8_t* shared_side = nullptr;  ///< per contact; null: nothing shared (one range)
  const Index* slot_of = nullptr;             ///< per contact with a side bit: its record
  ContactRecord* records = nullptr;
  bool track_overlap = true;  ///< fold each contact into `worst` (worst_overlap)

  // Contacts k .. k + lanes - 1; Shared: some spheres are shared (several ranges). `worst`: the
  // lanes' largest overlap / smaller radius so far (the overlap guard, worst_overlap).
  template <class T, class Normal, class Rolling, bool Shared>
  void lanes(const Normal& law, std::size_t k, T& worst) const noexcept {
    ContactSet& s = *c;
    const Index* ia = s.first.data() + k;
    const Index* ib = s.second.data() + k;
    // The positions, the normal law, then the motion: the law's arithmetic (the rough law's is
    // long) runs while few other vectors are live, so nothing is spilled around it (loading all
    // six records first was slower: docs/notes/performance-journal.md, "Issue 15, seventh part").
    V3<T> xa, xb, va, vb, wa, wb;
    T ra, rb, ma, mb, unused;
    gather4<T>(qx, ia, xa.x, xa.y, xa.z, ra);
    gather4<T>(qx, ib, xb.x, xb.y, xb.z, rb);
    const V3<T> d{minimum_image(xa.x - xb.x, length[0], inv_length[0]),
                  minimum_image(xa.y - xb.y, length[1], inv_length[1]),
                  minimum_image(xa.z - xb.z, length[2], inv_length[2])};
    PairParams<T> params;
    T half_compliance;
    if (table->count() == 1) {
      const PairProperties& pp = (*table)[0];
      params = {constant<T>(pp.effective_modulus), constant<T>(pp.effective_shear_modulus), constant<T>(pp.friction),
                constant<T>(pp.damping_ratio), constant<T>(pp.rolling_friction)};
      half_compliance = constant<T>(pp.half_compliance);
    } else {
      Index prop[simd::kLanes];
      for (int i = 0; i < kLanesOf<T>; ++i) prop[i] = material[ia[i]] * table->count() + material[ib[i]];
      params = gather_params<T>(*table, prop);
      half_compliance = gather_field<T>(*table, prop, &PairProperties::half_compliance);
    }
    // R* and m* of the pair were computed at the rebuild (the same expressions, pair_mixing.hpp).
    NormalKinematicsT<T> kin{constant<T>(0.0),
                             load<T>(s.effective_radius.data() + k),
                             params.effective_modulus,
                             half_compliance,
                             constant<T>(0.0),
                             {},
                             s.all_rough};
    if constexpr (Normal::kUsesRoughness) kin.roughness = load<T>(s.roughness.data() + k);
    for (int t = 0; t < Normal::kPairTerms; ++t) kin.terms[t] = load<T>(s.terms[t].data() + k);
    const T reach = law.reach(kin.roughness);
    const T dist = vsqrt(d.squared_norm());
    const T overlap = ra + rb - dist;
    if (track_overlap) worst_overlap(overlap, ra, rb, worst);
    const auto reached = overlap > -reach;
    // No lane within the law's reach (the pair list puts such pairs together, case_order):
    // the results every lane would get, without computing them.
    if (!any(reached)) return out_of_reach<T, Rolling, Shared>(k, overlap);
    // Out of reach: hand the law a gap beyond its reach, so that it returns regime none.
    kin.overlap = select(reached, overlap, -reach - 1.0);
    const NormalResultT<T> normal = law.evaluate(kin);
    gather4<T>(qv, ia, va.x, va.y, va.z, ma);
    gather4<T>(qv, ib, vb.x, vb.y, vb.z, mb);
    gather4<T>(qw, ia, wa.x, wa.y, wa.z, unused);
    gather4<T>(qw, ib, wb.x, wb.y, wb.z, unused);
    const V3<T> n = d * (1.0 / vmax(dist, constant<T>(1e-300)));
    const T la = ra - 0.5 * overlap, lb = rb - 0.5 * overlap;
    const V3<T> rate{strain_rate[0] * d.x, strain_rate[1] * d.y, strain_rate[2] * d.z};
    const ContactMotion<T> motion{n, va - vb + rate - (la * wa + lb * wb).cross(n), wa - wb,
                                  load<T>(s.effective_mass.data() + k)};
    ContactHistory<T> h{load3<T>(s.tangential, k), load<T>(s.tangential_stiffness.data() + k), V3<T>::zero()};
    if constexpr (Rolling::kHasHistory) h.rolling = load3<T>(s.rolling, k);
    const Resolved<T> res = resolve_with<Rolling, T>(normal, kin, motion, params, dt, h);
    store3<T>(s.tangential, k, h.spring);
    store<T>(s.tangential_stiffness.data() + k, h.spring_stiffness);
    store3<T>(s.force, k, res.force);
    const V3<T> moment = n.cross(res.tangential);
    if constexpr (Rolling::kHasHistory) {
      store3<T>(s.rolling, k, h.rolling);
      store3<T>(s.rolling_torque, k, res.rolling_torque);
    }
    store<T>(s.overlap.data() + k, overlap);
    if (s.keeps_response) {
      store<T>(s.stiffness.data() + k, res.stiffness);
      store<T>(s.damping.data() + k, res.damping);
    }
    // Direct accumulation, vectorised per sphere: the lanes' (x, y, z, 0) records by the
    // transpose of gather4, then one 32-byte add per sphere and quantity. The same additions
    // in the same order as scalar adds of each component: the same bits.
    simd::Record rf[simd::kLanes], rma[simd::kLanes], rmb[simd::kLanes];
    const V3<T> torque_a = la * moment, torque_b = lb * moment;  // the torques are minus these
    scatter4<T>(res.force.x, res.force.y, res.force.z, rf);
    scatter4<T>(torque_a.x, torque_a.y, torque_a.z, rma);
    scatter4<T>(torque_b.x, torque_b.y, torque_b.z, rmb);
    simd::Record rr[Rolling::kHasHistory ? simd::kLanes : 1];
    if constexpr (Rolling::kHasHistory)
      scatter4<T>(res.rolling_torque.x, res.rolling_torque.y, res.rolling_torque.z, rr);
    for (int i = 0; i < kLanesOf<T>; ++i) {
      if constexpr (std::is_same_v<T, double>)
        s.regime[k] = to_case(res.regime);
      else
        s.regime[k + i] = to_case(res.regime[i]);
    }
    add_to_spheres<T, Rolling, Shared>(k, ia, ib, rf, rma, rmb, rr);
  }

  // The lanes' terms added to their spheres' sums in lane order; Shared: a lane whose side bit
  // is set leaves that sphere's terms in its record instead (the gather adds them).
  template <class T, class Rolling, bool Shared>
  SDEM_ALWAYS_INLINE void add_to_spheres(std::size_t k, const Index* ia, const Index* ib, const simd::Record* rf,
                                         const simd::Record* rma, const simd::Record* rmb,
                                         const simd::Record* rr) const noexcept {
    SphereSums* const out = sums;  // a local: the stores below cannot change it
    for (int i = 0; i < kLanesOf<T>; ++i) {
      const Index a = ia[i], b = ib[i];
      const unsigned shared = Shared ? shared_side[k + i] : 0u;
      if (Shared && shared != 0u) {
        ContactRecord& r = records[slot_of[k + i]];
        r.force = rf[i];
        r.moment_first = rma[i];
        r.moment_second = rmb[i];
        if constexpr (Rolling::kHasHistory) r.rolling = rr[i];
      }
      if (!(shared & 1u)) {
        out[a].force += rf[i];
        out[a].torque -= rma[i];
        if constexpr (Rolling::kHasHistory) out[a].torque += rr[i];
      }
      if (!(shared & 2u)) {
        out[b].force -= rf[i];
        out[b].torque -= rmb[i];
        if constexpr (Rolling::kHasHistory) out[b].torque -= rr[i];
      }
    }
  }

  // The overlap guard's measure (measure.hpp, max_relative_overlap) of these lanes folded into
  // worst: overlap / min(r_a, r_b) where the overlap is positive. A lane's quotient is computed
  // only when it may exceed the lane's worst so far: q = fl(o / m) > w implies o > w m, so the
  // test o > fl(w m) (1 - 2^-50) lets every such lane through. The quotients are the
  // reference's, and a maximum does not depend on the order: the same value for any number of
  // threads and either order of the pairs.
  template <class T>
  SDEM_ALWAYS_INLINE static void worst_overlap(const T& overlap, const T& ra, const T& rb, T& worst) noexcept {
    const T m = vmin(ra, rb);
    const auto may_exceed = (overlap > 0.0) & (overlap > worst * m * (1.0 - 0x1p-50));
    if (any(may_exceed)) worst = select(may_exceed, vmax(worst, overlap / m), worst);
  }

  // Contacts k .. k + lanes - 1, none within the law's reach: what resolve_with gives such a
  // contact (regime none, no force, the history reset) is stored, and nothing is added to the
  // spheres. Their terms are zeros, and adding a zero leaves a sum's bits as they are: the
  // accumulators start at +0 and a sum of doubles is -0 only when every term is -0, so none
  // is ever -0. The same bits as the full path.
  template <class T, class Rolling, bool Shared>
  SDEM_ALWAYS_INLINE void out_of_reach(std::size_t k, const T& overlap) const noexcept {
    ContactSet& s = *c;
    const T zero = constant<T>(0.0);
    const V3<T> none = V3<T>::zero();
    store3<T>(s.tangential, k, none);
    store<T>(s.tangential_stiffness.data() + k, zero);
    store3<T>(s.force, k, none);
    if constexpr (Rolling::kHasHistory) {
      store3<T>(s.rolling, k, none);
      store3<T>(s.rolling_torque, k, none);
    }
    store<T>(s.overlap.data() + k, overlap);
    if (s.keeps_response) {
      store<T>(s.stiffness.data() + k, zero);
      store<T>(s.damping.data() + k, zero);
    }
    for (int i = 0; i < kLanesOf<T>; ++i) {
      if constexpr (Shared) {
        if (shared_side[k + i] != 0u) records[slot_of[k + i]] = ContactRecord{};
      }
      s.regime[k + i] = ContactCase::none;
    }
  }

  /// Contacts [begin, end); returns their largest overlap / smaller radius (0 if none overlaps):
  /// the overlap guard's measure (measure.hpp, max_relative_overlap) of these contacts.
  template <class Normal, class Rolling>
  double run(const Normal& law, const Rolling& rolling, std::size_t begin, std::size_t end) const {
    // A law may hand the loop a view of itself for the case at hand (RoughGwNormal::for_pair_loop).
    double worst = 0.0;
    if constexpr (requires { law.for_pair_loop(true, [](const auto&) {}); })
      law.for_pair_loop(c->all_rough, [&](const auto& view) { worst = run_law(view, rolling, begin, end); });
    else
      worst = run_law(law, rolling, begin, end);
    return worst;
  }

  template <class Normal, class Rolling>
  double run_law(const Normal& law, const Rolling&, std::size_t begin, std::size_t end) const {
    std::size_t k = begin;
    simd::Real worst = constant<simd::Real>(0.0);
    double worst_tail = 0.0;
    // Several ranges: the kernel with the per-lane side tests only for a vector with a lane on
    // a shared sphere (about 1 in 5 at two threads); the others run the one-range kernel, which
    // does the same for them. The side tests in every vector cost one thread 9 % of its step
    // with no sphere shared.
    static_assert(simd::kLanes <= 8, "a vector's side bytes fit one 8-byte word");
    for (; k + simd::kLanes <= end; k += simd::kLanes) {
      std::uint64_t sides = 0;
      if (shared_side != nullptr) std::memcpy(&sides, shared_side + k, simd::kLanes);
      if (sides == 0)
        lanes<simd::Real, Normal, Rolling, false>(law, k, worst);
      else
        lanes<simd::Real, Normal, Rolling, true>(law, k, worst);
    }
    for (; k < end; ++k) {
      if (shared_side == nullptr || shared_side[k] == 0)
        lanes<double, Normal, Rolling, false>(law, k, worst_tail);
      else
        lanes<double, Normal, Rolling, true>(law, k, worst_tail);
    }
    for (int i = 0; i < simd::kLanes; ++i) worst_tail = std::max(worst_tail, worst[i]);
    return worst_tail;
  }
};

/// Sphere-wall contacts [begin, end) of one ContactSet: a wall is a body of infinite radius and
/// mass with its own material and roughness. kLanes contacts at a time: each lane's geometry and
/// constants as one contact computes them, then the law, the damping and the tangential law in
/// vector form (the same operations per lane, so the same bits as one contact at a time).
struct WallKernel {
  const Vec3* x;
  const Vec3* v;
  const Vec3* w;
  const double* r;
  const double* mass;
  const double* roughness;
  const Index* material;
  const Wall* walls;
  const PairTable* table;
  double dt;
  ContactSet* c;

  // Contacts k .. k + lanes - 1; `worst` as in PairKernel::lanes (a wall's radius is infinite:
  // the sphere's is the smaller).
  template <class T, class Normal, class Rolling>
  SDEM_ALWAYS_INLINE void lanes(const Normal& law, std::size_t k, double& worst) const noexcept {
    ContactSet& s = *c;
    constexpr int kL = kLanesOf<T>;
    // Per lane, as one contact: the pair's constants, the overlap and the unit normal e_axis
    // times the wall's sign, the spheres' motion, the wall's velocity on its axis.
    double overlap[kL], reached[kL], radius[kL], modulus[kL], compliance[kL], sigma[kL], terms[kMaxPairTerms][kL];
    double shear[kL], friction[kL], damping_ratio[kL], rolling_friction[kL], m[kL], arm[kL];
    double n[3][kL], vel[3][kL], spin[3][kL], wall_velocity[3][kL];
    bool all_rough = true;
    for (int i = 0; i < kL; ++i) {
      const Index p = s.first[k + i];
      const Wall& wall = walls[s.second[k + i]];
      const PairProperties& pp = (*table)[material[p] * table->count() + wall.material];
      const PairGeometry g{combined_roughness(roughness[p], wall.roughness), r[p], pp.effective_modulus};
      const double reach = law.reach(g.roughness);
      overlap[i] = r[p] - wall.normal_sign * (x[p][wall.axis] - wall.position);
      if (overlap[i] > 0.0) worst = std::max(worst, overlap[i] / r[p]);
      const NormalKinematics kin = kinematics(law, g, overlap[i] > -reach ? overlap[i] : -reach - 1.0);
      reached[i] = kin.overlap;
      radius[i] = kin.effective_radius;
      modulus[i] = kin.effective_modulus;
      compliance[i] = kin.half_compliance;
      sigma[i] = kin.roughness;
      for (int t = 0; t < kMaxPairTerms; ++t) terms[t][i] = kin.terms[t];
      all_rough = all_rough && kin.all_rough;
      shear[i] = pp.effective_shear_modulus;
      friction[i] = pp.friction;
      damping_ratio[i] = pp.damping_ratio;
      rolling_friction[i] = pp.rolling_friction;
      m[i] = mass[p];
      arm[i] = r[p] - 0.5 * overlap[i];
      for (int q = 0; q < 3; ++q) {
        n[q][i] = q == wall.axis ? static_cast<double>(wall.normal_sign) : 0.0;
        vel[q][i] = v[p][q];
        spin[q][i] = w[p][q];
        wall_velocity[q][i] = q == wall.axis ? wall.velocity : 0.0;  // v - 0 leaves v's bits as they are
      }
    }
    NormalKinematicsT<T> kin{
        load<T>(reached), load<T>(radius), load<T>(modulus), load<T>(compliance), load<T>(sigma), {}, all_rough};
    for (int t = 0; t < kMaxPairTerms; ++t) kin.terms[t] = load<T>(terms[t]);
    auto vec = [](const double(&a)[3][kL]) { return V3<T>{load<T>(a[0]), load<T>(a[1]), load<T>(a[2])}; };
    const V3<T> normal = vec(n), wp = vec(spin);
    const V3<T> vc = vec(vel) - (load<T>(arm) * wp).cross(normal) - vec(wall_velocity);
    ContactHistory<T> h{load3<T>(s.tangential, k), load<T>(s.tangential_stiffness.data() + k), V3<T>::zero()};
    if constexpr (Rolling::kHasHistory) h.rolling = load3<T>(s.rolling, k);
    const PairParams<T> params{load<T>(modulus), load<T>(shear), load<T>(friction), load<T>(damping_ratio),
                               load<T>(rolling_friction)};
    const Resolved<T> res =
        resolve<Normal, Rolling, T>(law, kin, ContactMotion<T>{normal, vc, wp, load<T>(m)}, params, dt, h);
    store3<T>(s.tangential, k, h.spring);
    store<T>(s.tangential_stiffness.data() + k, h.spring_stiffness);
    store3<T>(s.force, k, res.force);
    store3<T>(s.moment, k, normal.cross(res.tangential));
    if constexpr (Rolling::kHasHistory) {
      store3<T>(s.rolling, k, h.rolling);
      store3<T>(s.rolling_torque, k, res.rolling_torque);
    }
    store<T>(s.overlap.data() + k, load<T>(overlap));
    store<T>(s.stiffness.data() + k, res.stiffness);
    store<T>(s.damping.data() + k, res.damping);
    for (int i = 0; i < kL; ++i) {
      if constexpr (std::is_same_v<T, double>)
        s.regime[k] = to_case(res.regime);
      else
        s.regime[k + i] = to_case(res.regime[i]);
    }
  }

  /// Contacts [begin, end); returns their largest overlap / radius (0 if none overlaps).
  template <class Normal, class Rolling>
  double run(const Normal& law, const Rolling&, std::size_t begin, std::size_t end) const {
    std::size_t k = begin;
    double worst = 0.0;
    for (; k + simd::kLanes <= end; k += simd::kLanes) lanes<simd::Real, Normal, Rolling>(law, k, worst);
    for (; k < end; ++k) lanes<double, Normal, Rolling>(law, k, worst);
    return worst;
  }
};

}  // namespace sdem::detail
