#pragma once
// The golden scenarios (tests/engine/test_golden.cpp): what was run, and where.
#include "engine/measure/measure.hpp"
#include "engine/simulation.hpp"
#include "ensemble/io/packing.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

namespace sdem::test::golden {

/// The build and the CPU: bits are only promised on the same pair.
struct Fingerprint {
  std::string build;  ///< compiler, version, build type, flags (SDEM_GOLDEN_BUILD from CMake)
  std::string cpu;    ///< /proc/cpuinfo model name, family, model, stepping, and a hash of its flags
  nlohmann::json to_json() const { return {{"build", build}, {"cpu", cpu}}; }
};

inline std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

inline Fingerprint fingerprint() {
  Fingerprint f;
  f.build = SDEM_GOLDEN_BUILD;
  std::ifstream in("/proc/cpuinfo");
  std::string line, model, family, number, stepping, flags;
  auto value = [&](const std::string& key, std::string& out) {
    if (out.empty() && line.rfind(key, 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) out = line.substr(std::min(line.size(), colon + 2));
    }
  };
  while (std::getline(in, line)) {
    value("model name", model);
    value("cpu family", family);
    value("model\t", number);
    value("stepping", stepping);
    value("flags", flags);
  }
  f.cpu = model + " family " + family + " model " + number + " stepping " + stepping + " flags " +
          std::to_string(fnv1a(flags.data(), flags.size()) % 1000000007ull);
  return f;
}

/// One engine set-up on the agitated benchmark packing (bench/data/agitated_5225.txt).
struct Setup {
  std::string name;
  std::string law = "hertz";
  std::string coefficients = "table";
  double sigma_r = 0.0;           ///< sigma_i / r_i [-]
  double mu = 10.0;               ///< [-]
  double asperity_density = 0.0;  ///< N of eq. 18 [1/m^2]
  double asperity_radius = 0.0;   ///< beta of eq. 18 [m]
  bool rolling = false;
  bool two_materials = false;  ///< every other sphere (by id) of a second, stiffer material
  int threads = 1;
  double local_damping = 0.0;
  Vec3 gravity = Vec3::Zero();
  std::uint64_t steps = 150;
  bool order_pairs_by_case = true;  ///< SimulationConfig::order_pairs_by_case (false: key order)
};

inline std::vector<Setup> setups() {
  std::vector<Setup> s(5);
  s[0].name = "hertz";
  s[1].name = "rough-table-2threads";
  s[1].law = "rough-gw";
  s[1].sigma_r = 0.005;
  s[1].threads = 2;
  s[2].name = "rough-gw-solver";
  s[2].law = "rough-gw";
  s[2].coefficients = "gw-solver";
  s[2].sigma_r = 0.005;
  s[3].name = "rough-closed-form-eq18-rolling-two-materials";
  s[3].law = "rough-gw";
  s[3].coefficients = "closed-form";
  s[3].sigma_r = 0.005;
  s[3].asperity_density = 1e8;
  s[3].asperity_radius = 1e-5;
  s[3].rolling = true;
  s[3].two_materials = true;
  s[3].local_damping = 0.2;
  s[3].gravity = Vec3(0.0, 0.0, -9.81);
  s[4].name = "rough-mixed-smooth-2threads";  // half the spheres smooth: the law's Hertz lanes
  s[4].law = "rough-gw";
  s[4].sigma_r = -0.01;  // < 0: sigma_r = 0.01 on even ids, 0 on odd ids
  s[4].threads = 2;
  s[4].rolling = true;
  return s;
}

struct FinalState {
  std::vector<double> hash;    ///< FNV-1a of every particle's state, as two 32-bit halves
  std::vector<double> sample;  ///< state of the first 64 spheres by id, energy, contacts, rebuilds
};

/// The simulation of a set-up, before its first step.
inline std::unique_ptr<Simulation> make_simulation(const Setup& s) {
  const Packing pk = read_packing_file(std::string(SDEM_SOURCE_DIR "/bench/data/agitated_5225.txt"));
  Material m;
  m.density = 2650.0;
  m.youngs_modulus = 5e9;
  m.poisson_ratio = 0.3;
  m.friction = 0.5;
  m.restitution = 0.5;
  m.rolling_friction = s.rolling ? 0.1 : 0.0;
  Material hard = m;
  hard.youngs_modulus = 2e10;
  hard.poisson_ratio = 0.2;
  hard.friction = 0.3;
  hard.restitution = 0.7;
  std::vector<Material> materials{m};
  if (s.two_materials) materials.push_back(hard);

  Particles particles;
  for (std::size_t i = 0; i < pk.radius.size(); ++i) {
    const Index mat = s.two_materials ? pk.id[i] % 2 : 0;
    const double sr = s.sigma_r >= 0.0 ? s.sigma_r : (pk.id[i] % 2 == 0 ? -s.sigma_r : 0.0);
    particles.add(pk.id[i], pk.position[i], pk.radius[i], materials[mat].density, mat, sr * pk.radius[i]);
    particles.velocity.back() = pk.velocity[i];
  }
  const Domain domain = periodic_cell(pk);
  SimulationConfig config;
  config.time_step = 6e-6;
  config.threads = s.threads;
  config.local_damping = s.local_damping;
  config.gravity = s.gravity;
  config.order_pairs_by_case = s.order_pairs_by_case;
  NormalLawParams law = default_law_params(s.law, "law");
  if (auto* rough = std::get_if<RoughGwParams>(&law)) {
    rough->mu = s.mu;
    rough->asperity_density = s.asperity_density;
    rough->asperity_radius = s.asperity_radius;
    rough->coefficients = parse_rough_coefficients(s.coefficients, "coefficients");
  }
  auto sim =
      std::make_unique<Simulation>(std::move(particles), domain, materials, make_contact_model(law, s.rolling), config);
  sim->set_strain_rate(Vec3(-0.5, 0.2, 0.3));  // a deforming cell: the affine terms and the rate term
  return sim;
}

inline FinalState run(const Setup& s) {
  const std::unique_ptr<Simulation> owned = make_simulation(s);
  Simulation& sim = *owned;
  sim.run(s.steps);

  const Particles& p = sim.particles();
  std::vector<std::size_t> by_id(p.size());
  std::iota(by_id.begin(), by_id.end(), std::size_t{0});
  std::sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  std::uint64_t h = 1469598103934665603ull;
  FinalState f;
  for (std::size_t k = 0; k < by_id.size(); ++k) {
    const std::size_t i = by_id[k];
    for (const Vec3* v : {&p.position[i], &p.velocity[i], &p.angular_velocity[i], &p.force[i], &p.torque[i]}) {
      h = fnv1a(v->data(), 3 * sizeof(double), h);
      if (k < 64) f.sample.insert(f.sample.end(), {v->x(), v->y(), v->z()});
    }
  }
  f.hash = {static_cast<double>(h >> 32), static_cast<double>(h & 0xffffffffull)};
  f.sample.push_back(kinetic_energy(sim.state()));
  f.sample.push_back(static_cast<double>(sim.pair_contacts().active()));
  f.sample.push_back(static_cast<double>(sim.rebuilds()));
  for (int q = 0; q < 3; ++q) f.sample.push_back(sim.domain().length[q]);
  return f;
}

}  // namespace sdem::test::golden
