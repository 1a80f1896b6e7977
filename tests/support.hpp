#pragma once
// Helpers shared by the tests: small set-ups built directly on the engine API.
#include "engine/simulation.hpp"
#include "ensemble/io/random_stream.hpp"

#include <cmath>
#include <vector>

namespace sdem::test {

/// The rough-gw law with one mu [-] from `source`.
inline RoughGwNormal rough_law(double mu, RoughCoefficients source = RoughCoefficients::table) {
  RoughGwParams p;
  p.mu = mu;
  p.coefficients = source;
  return RoughGwNormal(p);
}

/// One rough-gw contact as the law sees it: overlap [m], R* [m], E* [Pa], sigma [m], with the
/// law's pair terms.
inline NormalKinematics rough_contact(double overlap, double reff, double estar, double sigma) {
  return {overlap,    reff, estar, 0.5 / estar, sigma, RoughGwNormal::pair_terms(PairGeometry{sigma, reff, estar}),
          sigma > 0.0};
}

inline Material elastic_material(double restitution = 1.0, double friction = 0.0) {
  Material m;
  m.density = 2500.0;
  m.youngs_modulus = 1e8;
  m.poisson_ratio = 0.25;
  m.restitution = restitution;
  m.friction = friction;
  return m;
}

/// Effective modulus E* of two bodies of one material [Pa].
inline double effective_modulus(const Material& m) {
  return m.youngs_modulus / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
}

/// Random non-overlapping spheres in a periodic cube of side `box` by sequential placement.
/// An FCC lattice of 4 n^3 equal spheres of radius r [m] in a cubic periodic cell of side n a,
/// a = (2 r - overlap) sqrt 2, so that each sphere overlaps its 12 neighbours by `overlap` [m].
inline Particles fcc_lattice(int n, double r, double overlap, double density) {
  const double a = (2.0 * r - overlap) * std::sqrt(2.0);  // cubic cell: neighbours at a / sqrt 2
  const Vec3 basis[4] = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
  Particles p;
  Index id = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const Vec3& b : basis) p.add(id++, a * (Vec3(i, j, k) + b + Vec3(0.25, 0.25, 0.25)), r, density);
  return p;
}

inline Particles random_gas(std::size_t n, double box, double r_min, double r_max, double density, std::uint64_t seed,
                            const Domain& domain) {
  RandomStream rs(seed, 0, 0, StreamId::positions), sizes(seed, 0, 0, StreamId::sizes);
  Particles p;
  std::size_t attempts = 0;
  while (p.size() < n && attempts < 1000000) {
    ++attempts;
    const double r = r_min + (r_max - r_min) * sizes.uniform();
    const Vec3 x(box * rs.uniform(), box * rs.uniform(), box * rs.uniform());
    bool free = true;
    for (int q = 0; q < 3 && free; ++q) {
      if (!domain.periodic[q] && (x[q] < r || x[q] > box - r)) free = false;
    }
    for (std::size_t j = 0; j < p.size() && free; ++j) {
      if (domain.minimum_image(x - p.position[j]).norm() < r + p.radius[j]) free = false;
    }
    if (free) p.add(static_cast<Index>(p.size()), x, r, density);
  }
  return p;
}

/// Elastic (Hertz) energy stored in the active contacts: 2/5 F delta for each, with F the
/// elastic force 4/3 E* sqrt(R*) delta^(3/2) [J].
inline double hertz_elastic_energy(const Simulation& sim) {
  double e = 0.0;
  auto add = [&](const ContactConstants& cc, double d) {
    if (d <= 0.0) return;
    const PairProperties& pp = sim.material_pairs()[cc.properties];
    e += 2.0 / 5.0 * 4.0 / 3.0 * pp.effective_modulus * std::sqrt(cc.effective_radius) * std::pow(d, 2.5);
  };
  const ContactSet& c = sim.pair_contacts();
  for (std::size_t k = 0; k < c.size(); ++k) add(pair_constants(sim.state(), c.first[k], c.second[k]), c.overlap[k]);
  const ContactSet& w = sim.wall_contacts();
  for (std::size_t k = 0; k < w.size(); ++k) add(wall_constants(sim.state(), w.first[k], w.second[k]), w.overlap[k]);
  return e;
}

}  // namespace sdem::test
