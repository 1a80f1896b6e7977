// One paper-scale oedometer realisation (section 7 of the paper): 5,225 spheres, Gaussian radii
// (mean 1.5 cm, relative deviation 0.25, truncated at +-2 sd), generated at solid fraction 0.35
// in a 1:1:2 box (about 0.5 x 0.5 x 1.0 m, NOTES item 4), isotropic compression to 0.5 MPa in
// the periodic-lateral cell, 1D consolidation to 20 % axial strain, records every 0.5 %.
// Usage: bench_oedometer [sigma_r=0.005] [youngs_modulus=70e9] [threads=1] [isotropic-only=0]
// Prints the time and steps of each stage, and the final record. The overlap guard is the shipped
// study's (simulation/max_overlap 0.75).
#include "engine/loading/laboratory.hpp"
#include "ensemble/io/random_stream.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

using namespace sdem;

namespace {

int run(int argc, char** argv) {
  const double sigma_r = argc > 1 ? std::atof(argv[1]) : 0.005;
  const double modulus = argc > 2 ? std::atof(argv[2]) : 70e9;
  const int threads = argc > 3 ? std::atoi(argv[3]) : 1;
  const bool isotropic_only = argc > 4 && std::atoi(argv[4]) != 0;
  auto clock = [] { return std::chrono::steady_clock::now(); };
  auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  auto t0 = clock();
  SpecimenSpec spec;
  spec.count = 5225;
  spec.sizes.mean = 0.015;
  spec.sizes.relative_sd = 0.25;
  spec.solid_fraction = 0.35;
  spec.aspect = Vec3(1.0, 1.0, 2.0);
  spec.periodic = {true, true, false};
  spec.roughness.relative = sigma_r;
  auto stream = [](StreamId id) {
    auto s = std::make_shared<RandomStream>(2018, 0, 0, id);
    return UniformSource([s] { return s->uniform(); });
  };
  Specimen s =
      generate_specimen(spec, stream(StreamId::sizes), stream(StreamId::positions), stream(StreamId::roughness));
  Material m;
  m.youngs_modulus = modulus;
  m.poisson_ratio = 0.3;
  m.density = 2650.0;
  m.friction = 0.5;
  m.restitution = 0.5;
  Material wall = m;
  wall.friction = 0.0;
  ContactModel model;
  model.normal = RoughGwNormal{};
  SimulationConfig config;
  config.threads = threads;
  Laboratory lab(std::move(s), CellKind::periodic_lateral, {m, wall}, 1, model, config);
  // As studies/paper-oedometer.json: 20 % strain of unbreakable spheres takes the largest overlap
  // to about 0.5 of the smaller radius (docs/PHYSICS.md, "The paper's studies").
  lab.set_overlap_limit(0.75);
  auto t1 = clock();
  IsotropicSpec iso;
  iso.pressure = 5e5;
  LabRecord last;
  const StageSummary si = lab.isotropic(iso, [&](const LabRecord& r) { last = r; });
  auto t2 = clock();
  std::printf(
      "generation %.2f s; isotropic %.1f s, %llu steps (dt %.3g s): porosity %.4f, Z %.3f, cases I/II/III "
      "%.3f/%.3f/%.3f\n",
      secs(t0, t1), secs(t1, t2), static_cast<unsigned long long>(si.steps), lab.simulation().time_step(),
      last.porosity, last.coordination.mean, last.cases.share[0], last.cases.share[1], last.cases.share[2]);
  std::fflush(stdout);
  if (isotropic_only) return 0;
  LoadingSpec load;
  load.final_strain = 0.2;
  load.record_every = 0.005;
  int records = 0;
  const StageSummary so = lab.oedometer(load, [&](const LabRecord& r) {
    last = r;
    ++records;
  });
  auto t3 = clock();
  std::printf(
      "oedometer %.1f s, %llu steps, %d records, max inertial number %.2e: sigma_zz %.4g Pa, porosity %.4f, "
      "cases I/II/III %.3f/%.3f/%.3f\n",
      secs(t2, t3), static_cast<unsigned long long>(so.steps), records, so.peak_inertial_number,
      last.stress_contacts(2, 2), last.porosity, last.cases.share[0], last.cases.share[1], last.cases.share[2]);
  std::printf("total %.1f s\n", secs(t0, t3));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // a failed run (the overlap guard, say): its message, exit 1
    std::fprintf(stderr, "bench_oedometer: %s\n", e.what());
    return 1;
  }
}
