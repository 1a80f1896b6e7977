// The virtual laboratory: isotropic compression in both cells, oedometer and triaxial loading,
// and an FCC lattice whose porosity and stress are known exactly.
#include "engine/core/error.hpp"
#include "engine/loading/laboratory.hpp"
#include "ensemble/io/random_stream.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sdem;

namespace {

UniformSource stream(std::uint64_t seed, StreamId id) {
  auto s = std::make_shared<RandomStream>(seed, 0, 0, id);
  return [s] { return s->uniform(); };
}

Laboratory make_lab(CellKind cell, std::size_t n, std::uint64_t seed) {
  SpecimenSpec spec;
  spec.count = n;
  spec.sizes.mean = 0.005;
  spec.sizes.relative_sd = 0.2;
  spec.solid_fraction = 0.3;
  const bool lateral = cell != CellKind::walls;
  spec.periodic = {lateral, lateral, cell == CellKind::periodic};
  Specimen s = generate_specimen(spec, stream(seed, StreamId::sizes), stream(seed, StreamId::positions),
                                 stream(seed, StreamId::roughness));
  Material m = test::elastic_material(0.5, 0.3);
  m.youngs_modulus = 5e8;
  Material wall = m;
  wall.friction = 0.0;
  return Laboratory(std::move(s), cell, {m, wall}, 1, ContactModel{}, SimulationConfig{});
}

}  // namespace

TEST_CASE("Isotropic compression reaches p0, and walls and contacts agree", "[laboratory][isotropic][slow]") {
  const CellKind cell = GENERATE(CellKind::walls, CellKind::periodic_lateral, CellKind::periodic);
  Laboratory lab = make_lab(cell, 400, 3);
  IsotropicSpec iso;
  iso.pressure = 1e5;
  iso.friction = 0.1;              // preparation friction differs from the test's 0.3
  iso.max_inertial_number = 1e-2;  // binding (checked below), and 5x fewer steps than the default
  LabRecord last;
  const Vec3 length0 = sample_box(lab.simulation().state()).length;
  const double t0 = lab.simulation().time();
  const StageSummary s = lab.isotropic(iso, [&](const LabRecord& r) { last = r; });
  INFO("cell " << static_cast<int>(cell) << ", steps " << s.steps);
  // The quasi-static cap: no axis shortened faster than edot_max = I_max / (d sqrt(rho / p0)),
  // measured from the lengths alone: ln(L0 / L) <= edot_max t.
  const double rho = lab.simulation().materials()[0].density;
  const double edot_max = iso.max_inertial_number / (lab.mean_diameter() * std::sqrt(rho / iso.pressure));
  const Vec3 length = sample_box(lab.simulation().state()).length;
  for (int q = 0; q < 3; ++q)
    CHECK(std::log(length0[q] / length[q]) <= edot_max * (lab.simulation().time() - t0) * (1.0 + 1e-6));
  CHECK(s.peak_inertial_number <= iso.max_inertial_number * (1.0 + 1e-6));
  CHECK(s.peak_inertial_number > 0.5 * iso.max_inertial_number);  // the cap is what limits the preparation
  CHECK(s.quasi_static);
  CHECK(last.stage == "isotropic");
  const Mat3 c = last.stress_contacts;
  for (int q = 0; q < 3; ++q) CHECK(c(q, q) == Approx(1e5).epsilon(0.01));
  // In the quasi-static state the wall stresses equal the contact stress (within 2 %).
  for (std::size_t w = 0; w < lab.simulation().walls().size(); ++w) {
    const int q = lab.simulation().walls()[w].axis;
    CHECK(wall_stress(lab.simulation().state(), w) == Approx(c(q, q)).epsilon(0.02));
  }
  CHECK(last.unbalanced < 1e-3);
  CHECK(last.porosity > 0.3);
  CHECK(last.porosity < 0.5);
  // The test's friction is back after the preparation.
  CHECK(lab.simulation().material_pairs()(0, 0).friction == 0.3);
  CHECK(lab.simulation().material_pairs()(0, 1).friction == 0.0);
}

TEST_CASE("Oedometer: no lateral strain, the true rate keeps I at the limit as the stress grows",
          "[laboratory][oedometer][slow]") {
  const CellKind cell = GENERATE(CellKind::periodic_lateral, CellKind::periodic, CellKind::walls);
  INFO("cell " << static_cast<int>(cell));
  Laboratory lab = make_lab(cell, 400, 5);
  IsotropicSpec iso;
  iso.pressure = 1e5;
  iso.max_inertial_number = 0.1;  // the preparation is not under test
  lab.isotropic(iso, {});
  const Vec3 lateral = sample_box(lab.simulation().state()).length;
  LoadingSpec load;
  load.final_strain = 0.02;
  load.record_every = 0.002;
  std::vector<LabRecord> records;
  const double t0 = lab.simulation().time();
  const double p0 = contact_stress(lab.simulation().state()).trace() / 3.0;
  const StageSummary s = lab.oedometer(load, [&](const LabRecord& r) { records.push_back(r); });
  REQUIRE(records.size() == 10);
  double mass = 0.0, volume = 0.0;  // the particles' density (the specimen's, not the contact material's)
  for (std::size_t i = 0; i < lab.simulation().particles().size(); ++i) {
    mass += lab.simulation().particles().mass[i];
    volume += 4.0 / 3.0 * kPi * std::pow(lab.simulation().particles().radius[i], 3);
  }
  const double rho = mass / volume;
  // The true rate at which I = edot d sqrt(rho / p) is the limit, at mean stress p.
  auto rate_at = [&](double p) { return load.max_inertial_number / (lab.mean_diameter() * std::sqrt(rho / p)); };
  double time = t0, log_strain = 0.0, p_before = p0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    INFO("record " << i);
    const LabRecord& r = records[i];
    CHECK(r.nominal_strain == Approx(0.002 * (i + 1)).margin(1e-12));
    const double p = r.stress_contacts.trace() / 3.0;
    // The record is taken at the first step past its grid point: within one step's strain, the
    // rate of the limit times dt (~2.5e-6 here).
    const double one_step = rate_at(p) * lab.simulation().time_step();
    CHECK(r.axial_strain >= r.nominal_strain - 1e-12);
    CHECK(r.axial_strain <= r.nominal_strain + 1.2 * one_step);
    // The mean true rate v_rel / H between two records, -d ln(1 - e) / dt, lies between the
    // rates of the limit at the stresses at its ends (the stress grows: the rate follows it
    // from below, rising by at most 0.1 % a step).
    const double mean_rate = (-std::log(1.0 - r.axial_strain) - log_strain) / (r.time - time);
    if (i + 1 < records.size()) {  // the last step lands on the final strain
      CHECK(mean_rate >= 0.95 * rate_at(std::min(p_before, p)));
      CHECK(mean_rate <= 1.02 * rate_at(std::max(p_before, p)));
      // and I, from the rate of its step and the record's own stress, at the limit.
      CHECK(r.inertial_number == Approx(load.max_inertial_number).epsilon(0.02));
    }
    // The quasi-static measures of docs/PHYSICS.md, "Loading rate", within their bounds.
    CHECK(r.kinetic_energy < 0.02 * r.elastic_energy);
    CHECK(r.unbalanced < 0.02);
    if (cell != CellKind::periodic)
      CHECK(std::abs(r.stress_walls(2, 2) - r.stress_contacts(2, 2)) < 0.02 * r.stress_contacts(2, 2));
    if (i + 1 == records.size()) CHECK(r.axial_strain == Approx(load.final_strain).margin(1e-12));
    time = r.time;
    log_strain = -std::log(1.0 - r.axial_strain);
    p_before = p;
  }
  // The stress grew by half at least, so a rate held from the start would have left I well
  // below the limit at the end: rate_at(p_end) / rate_at(p0) = sqrt(p_end / p0).
  CHECK(records.back().stress_contacts.trace() / 3.0 > 1.5 * p0);
  CHECK(sample_box(lab.simulation().state()).length[0] == lateral[0]);  // lateral strain exactly zero
  CHECK(sample_box(lab.simulation().state()).length[1] == lateral[1]);
  // 1D consolidation: the volumetric strain equals the axial strain.
  CHECK(records.back().volumetric_strain == Approx(records.back().axial_strain).epsilon(1e-9));
  CHECK(s.peak_inertial_number <= load.max_inertial_number * (1.0 + kLoadingInertialBand));
  CHECK(s.quasi_static);
}

TEST_CASE("Triaxial: sigma_3 stays at its target, axial strain at the rate", "[laboratory][triaxial][slow]") {
  const CellKind cell = GENERATE(CellKind::walls, CellKind::periodic);
  INFO("cell " << static_cast<int>(cell));
  Laboratory lab = make_lab(cell, 400, 7);
  IsotropicSpec iso;
  iso.pressure = 1e5;
  iso.max_inertial_number = 0.1;  // the preparation is not under test
  lab.isotropic(iso, {});
  LoadingSpec load;
  load.confining = 1e5;
  load.final_strain = 0.02;
  load.record_every = 0.002;
  load.axial_strain_rate = 0.5;
  std::vector<LabRecord> records;
  lab.triaxial(load, [&](const LabRecord& r) { records.push_back(r); });
  REQUIRE(records.size() == 10);
  // The lateral boundary stress: the walls', or Love-Weber on the periodic lateral axes.
  const bool walls = cell == CellKind::walls;
  for (const LabRecord& r : records) {
    const Mat3& lateral = walls ? r.stress_walls : r.stress_contacts;
    CHECK(lateral(0, 0) == Approx(1e5).epsilon(0.01));
    CHECK(lateral(1, 1) == Approx(1e5).epsilon(0.01));
    // At the first step past its grid point: within one step's strain at the nominal rate.
    CHECK(r.axial_strain >= r.nominal_strain - 1e-12);
    CHECK(r.axial_strain <= r.nominal_strain + 1.2 * load.axial_strain_rate * lab.simulation().time_step());
  }
  CHECK(records.back().stress_contacts(2, 2) > 1.1e5);  // deviatoric load builds up
}

TEST_CASE("FCC lattice: porosity and stress exactly", "[laboratory][measure]") {
  // Periodic FCC lattice of 4 n^3 equal spheres. Touching: solid fraction pi / (3 sqrt 2).
  // Compressed by an overlap d: each of the 6 N contacts carries the Hertz force F, and the
  // Love-Weber stress is isotropic, sigma = 6 N F l / (3 V), l = 2 r - d.
  const double r = 0.01, d = GENERATE(0.0, 1e-5);
  const int n = 4;
  const double a = (2.0 * r - d) * std::sqrt(2.0);  // cubic cell: neighbours at a / sqrt 2
  Particles p = test::fcc_lattice(n, r, d, 2500.0);
  Domain dom;
  dom.periodic = {true, true, true};
  dom.length = Vec3(n * a, n * a, n * a);
  Material m = test::elastic_material(1.0, 0.0);
  Simulation sim(std::move(p), dom, {m}, ContactModel{}, SimulationConfig{});
  sim.compute_forces();
  const double v = dom.length.prod();
  const double N = 4.0 * n * n * n;
  if (d == 0.0) {
    CHECK(porosity(sim.state()) == Approx(1.0 - kPi / (3.0 * std::sqrt(2.0))).epsilon(1e-12));
    CHECK(contact_stress(sim.state()).norm() < 1e-6);  // touching: no force beyond round-off
  } else {
    CHECK(coordination(sim.state()).mean == Approx(12.0));
    const double f = 4.0 / 3.0 * test::effective_modulus(m) * std::sqrt(0.5 * r) * std::pow(d, 1.5);
    const double expected = 6.0 * N * f * (2.0 * r - d) / (3.0 * v);
    const Mat3 s = contact_stress(sim.state());
    for (int q = 0; q < 3; ++q) CHECK(s(q, q) == Approx(expected).epsilon(1e-9));
    CHECK(std::abs(s(0, 1)) < 1e-9 * expected);
    // Porosity: spheres minus the 6 N lens overlaps of height d, exactly.
    const double h = d / 2.0;  // each sphere loses a cap of height d/2 per contact
    const double cap = kPi * h * h * (3.0 * r - h) / 3.0;
    const double solid = N * (4.0 / 3.0 * kPi * r * r * r) - 6.0 * N * 2.0 * cap;
    CHECK(porosity(sim.state()) == Approx(1.0 - solid / v).epsilon(1e-9));
  }
}

TEST_CASE("Laboratory bad input", "[laboratory][input]") {
  Laboratory lab = make_lab(CellKind::walls, 50, 9);
  IsotropicSpec iso;
  iso.pressure = -1.0;
  CHECK_THROWS_WITH(lab.isotropic(iso, {}), "isotropic/pressure: must be > 0 Pa (got -1)");
  iso.pressure = 1e5;
  iso.max_inertial_number = 0.0;
  CHECK_THROWS_WITH(lab.isotropic(iso, {}),
                    "isotropic/max_inertial_number: must be > 0 (the cap on I = edot d sqrt(rho / p) while the cell "
                    "compresses) (got 0)");
  CHECK_THROWS_WITH(lab.set_overlap_limit(0.0),
                    "overlap limit: must be in (0, 1], a fraction of the smaller radius (got 0)");
  CHECK_THROWS_WITH(lab.set_overlap_limit(1.01),
                    "overlap limit: must be in (0, 1], a fraction of the smaller radius (got 1.01)");
  LoadingSpec load;
  load.final_axial_stress = -1.0;
  CHECK_THROWS_WITH(lab.oedometer(load, {}), "oedometer/final_axial_stress: must be >= 0 Pa (compression +) (got -1)");
  load.final_axial_stress.reset();
  load.final_strain = 0.0;  // the start
  CHECK_THROWS_WITH(lab.oedometer(load, {}),
                    "oedometer/final_strain: equals the strain the stage starts from (0); final_strain is "
                    "cumulative since the first loading stage");
  load.confining = -5.0;
  CHECK_THROWS_WITH(lab.triaxial(load, {}), "triaxial/confining: must be > 0 Pa (got -5)");
}

TEST_CASE("A stage fails on excessive overlap", "[laboratory][failure]") {
  // 1 MPa on spheres of E = 1 MPa: Hertz overlaps of order R; the stage must stop, not go on.
  SpecimenSpec spec;
  spec.count = 60;
  spec.sizes.mean = 0.005;
  spec.sizes.relative_sd = 0.1;
  Specimen s = generate_specimen(spec, stream(1, StreamId::sizes), stream(1, StreamId::positions),
                                 stream(1, StreamId::roughness));
  Material soft = test::elastic_material(0.5, 0.3);
  soft.youngs_modulus = 1e6;
  Material wall = soft;
  wall.friction = 0.0;
  Laboratory lab(std::move(s), CellKind::walls, {soft, wall}, 1, ContactModel{}, SimulationConfig{});
  IsotropicSpec iso;
  iso.pressure = 1e6;
  CHECK_THROWS_AS(lab.isotropic(iso, {}), RunFailure);
  CHECK_THROWS_WITH(lab.isotropic(iso, {}), Catch::StartsWith("isotropic: excessive overlap"));
}

namespace {

// Largest overlap / smaller radius by brute force over all sphere pairs (minimum image), from the
// positions alone: independent of the contact set the laboratory reads.
double brute_force_overlap(const Simulation& sim) {
  const Particles& p = sim.particles();
  double worst = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double gap = sim.domain().minimum_image(p.position[i] - p.position[j]).norm();
      const double d = p.radius[i] + p.radius[j] - gap;
      if (d > 0.0) worst = std::max(worst, d / std::min(p.radius[i], p.radius[j]));
    }
  return worst;
}

}  // namespace

TEST_CASE("The overlap guard: records' max_overlap by brute force, the peak, and the chosen limit",
          "[laboratory][failure]") {
  Laboratory lab = make_lab(CellKind::periodic, 300, 11);
  IsotropicSpec iso;
  iso.pressure = 1e5;
  iso.max_inertial_number = 0.1;  // the preparation is not under test
  std::vector<double> at_records, brute;
  auto sink = [&](const LabRecord& r) {
    at_records.push_back(r.largest_overlap);
    brute.push_back(brute_force_overlap(lab.simulation()));
  };
  lab.isotropic(iso, sink);
  LoadingSpec load;
  load.final_strain = 0.02;
  load.record_every = 0.005;
  lab.oedometer(load, sink);
  REQUIRE(at_records.size() == 5);
  for (std::size_t i = 0; i < at_records.size(); ++i) {
    CHECK(at_records[i] == Approx(brute[i]).epsilon(1e-9));
    CHECK(lab.peak_overlap() >= at_records[i]);
  }
  CHECK(at_records.back() > at_records.front());  // loading raises the overlaps
  // A guard below what the test needs ends it, naming the limit.
  Laboratory strict = make_lab(CellKind::periodic, 300, 11);
  strict.set_overlap_limit(0.5 * at_records.front());
  CHECK_THROWS_WITH(strict.isotropic(iso, {}), Catch::Contains("above the overlap limit"));
  CHECK(strict.peak_overlap() > 0.5 * at_records.front());
}

TEST_CASE("Load-unload-reload: legs to a strain or a stress, unloading stiffer than loading",
          "[laboratory][oedometer][cycle][slow]") {
  const CellKind cell = GENERATE(CellKind::periodic, CellKind::periodic_lateral);
  INFO("cell " << static_cast<int>(cell));
  Laboratory lab = make_lab(cell, 400, 13);
  IsotropicSpec iso;
  iso.pressure = 1e5;
  iso.max_inertial_number = 0.1;  // the preparation is not under test
  lab.isotropic(iso, {});
  std::vector<LabRecord> rec;
  auto sink = [&](const LabRecord& r) { rec.push_back(r); };
  LoadingSpec load;
  load.record_every = 0.001;
  load.final_strain = 0.01;
  lab.oedometer(load, sink);
  const std::size_t peak = rec.size() - 1;
  load.final_strain = 0.008;  // below the start: unloads
  const StageSummary unload = lab.oedometer(load, sink);
  // As the stress drops the default rate slows down: I stays at the limit (checked every 100 steps).
  CHECK(unload.peak_inertial_number <= 1.02e-3);
  const std::size_t low = rec.size() - 1;
  const double target = rec[peak].stress_contacts(2, 2) * 1.2;
  load.final_axial_stress = target;  // reload to 1.2 x the peak stress
  lab.oedometer(load, sink);
  // Legs: 10 records up, 2 down, then up to the stress on the grid (multiples of record_every).
  REQUIRE(peak == 9);
  REQUIRE(low == 11);
  CHECK(rec[10].nominal_strain == Approx(0.009).margin(1e-12));
  CHECK(rec[11].nominal_strain == Approx(0.008).margin(1e-12));
  for (std::size_t i = 10; i <= low; ++i) {
    CHECK(rec[i].stage_index == 2);
    CHECK(rec[i].axial_strain == Approx(rec[i].nominal_strain).epsilon(2e-3));
    CHECK(rec[i].stress_contacts(2, 2) < rec[i - 1].stress_contacts(2, 2));  // unloading
  }
  for (std::size_t i = low + 1; i + 1 < rec.size(); ++i) {
    CHECK(rec[i].stage_index == 3);
    const double grid = rec[i].nominal_strain / 0.001;
    CHECK(grid == Approx(std::round(grid)).margin(1e-9));
  }
  // The stress leg ends once the axial stress reaches its target (within one check's travel).
  const LabRecord& end = rec.back();
  CHECK(end.stage_index == 3);
  CHECK(end.nominal_strain == end.axial_strain);
  const double axial_end = cell == CellKind::periodic ? end.stress_contacts(2, 2) : end.stress_walls(2, 2);
  CHECK(axial_end >= target);
  CHECK(axial_end == Approx(target).epsilon(0.01));
  // Unloading is stiffer than loading at the same stress: the unloading secant modulus against the
  // loading tangent modulus where loading passed the same stresses.
  auto sz = [&](std::size_t i) { return rec[i].stress_contacts(2, 2); };
  auto ez = [&](std::size_t i) { return rec[i].axial_strain; };
  const double unloading = (sz(peak) - sz(low)) / (ez(peak) - ez(low));
  std::size_t j = 1;
  while (j < peak && sz(j) < sz(low)) ++j;  // the loading interval that covers sigma(low) .. sigma(peak)
  const double loading = (sz(peak) - sz(j - 1)) / (ez(peak) - ez(j - 1));
  INFO("unloading " << unloading << " Pa, loading " << loading << " Pa");
  CHECK(unloading > 1.5 * loading);
}

TEST_CASE("A small cycle of a frictionless FCC lattice returns to its start", "[laboratory][cycle]") {
  // Every sphere of a perfect lattice has the same neighbourhood: the deformation stays affine and
  // elastic, so a cycle of 1e-4 axial strain must come back to the start state.
  const double r = 0.005, d = 2e-6;
  const int n = 3;
  const double a = (2.0 * r - d) * std::sqrt(2.0);
  Specimen sp;
  sp.particles = test::fcc_lattice(n, r, d, 2650.0);
  sp.box_hi = Vec3::Constant(n * a);
  Material m = test::elastic_material(0.5, 0.0);  // frictionless
  m.youngs_modulus = 1e9;
  Laboratory lab(std::move(sp), CellKind::periodic, {m, m}, 1, ContactModel{}, SimulationConfig{});
  const Mat3 s0 = contact_stress(lab.simulation().state());
  std::vector<Vec3> x0(lab.simulation().particles().size());  // by id (the engine reorders spheres)
  for (std::size_t i = 0; i < x0.size(); ++i)
    x0[lab.simulation().particles().id[i]] = lab.simulation().particles().position[i];
  LoadingSpec load;
  load.record_every = 5e-5;
  load.final_strain = 1e-4;
  std::vector<LabRecord> rec;
  lab.oedometer(load, [&](const LabRecord& x) { rec.push_back(x); });
  CHECK(rec.back().stress_contacts(2, 2) > 1.01 * s0(2, 2));  // it loaded
  load.final_strain = 0.0;
  lab.oedometer(load, [&](const LabRecord& x) { rec.push_back(x); });
  lab.simulation().run(200);  // settle at the start strain
  const Mat3 s1 = contact_stress(lab.simulation().state());
  CHECK((s1 - s0).norm() <= 1e-6 * s0.norm());
  CHECK(sample_box(lab.simulation().state()).length[2] == Approx(n * a).epsilon(1e-9));
  double moved = 0.0;
  for (std::size_t i = 0; i < x0.size(); ++i) {
    const std::size_t k = lab.simulation().find(static_cast<Index>(i));
    moved = std::max(moved,
                     lab.simulation().domain().minimum_image(lab.simulation().particles().position[k] - x0[i]).norm());
  }
  CHECK(moved <= 1e-6 * r);
}

TEST_CASE("Stiffness probes of an FCC lattice give the closed-form lattice moduli", "[laboratory][stiffness]") {
  // Equal Hertz-Mindlin spheres on an FCC lattice, cube axes: each sphere has 12 neighbours along
  // <110> at branch length l = 2r - delta, and the cell holds 4 spheres per a^3. An affine strain
  // eps is exact on the lattice (every site is a centre of symmetry). Per contact of normal n the
  // force on a sphere changes by
  //   df = k_n l (n.eps.n) n + (k_t l + F_n) (eps.n - (n.eps.n) n)
  // (stretch; the Mindlin spring; the normal force turning with the branch) and the branch by
  // l eps.n, so the Love-Weber stress changes by
  //   d sigma = (1/V) sum_c [df l n' + F_n l n (eps.n)'] - sigma tr(eps)
  // (symmetrised), with k_n = 2 E* sqrt(R* delta), k_t = 8 G* sqrt(R* delta) and
  // F_n = 4/3 E* sqrt(R*) delta^(3/2). Without the F_n terms these are C11 = 4 l^2 (k_n + k_t) / a^3
  // and C12 = 2 l^2 (k_n - k_t) / a^3; the F_n terms are of order delta / l.
  // At the default time-step factor and at the largest studied (docs/PHYSICS.md, "Time-step
  // margin"): the probes' moduli do not depend on it.
  for (const double safety : {0.2, 0.5}) {
    const double r = 0.005, E = 1e9, nu = 0.25;
    const int n = 3;
    Specimen sp;
    sp.particles = test::fcc_lattice(n, r, 1e-6, 2650.0);
    sp.box_hi = Vec3::Constant(n * (2.0 * r - 1e-6) * std::sqrt(2.0));
    Material m = test::elastic_material(0.5, 0.5);
    m.youngs_modulus = E;
    m.poisson_ratio = nu;
    SimulationConfig config;
    config.time_step_safety = safety;
    Laboratory lab(std::move(sp), CellKind::periodic, {m, m}, 1, ContactModel{}, config);
    StiffnessSpec spec;
    spec.pressures = {5e4, 1e5, 2e5, 4e5, 8e5};
    spec.amplitude = 1e-6;
    const double estar = E / (2.0 * (1.0 - nu * nu));
    const double gstar = 1.0 / (2.0 * 2.0 * (2.0 - nu) * (1.0 + nu) / E);
    std::vector<Vec3> directions;
    for (int q = 0; q < 3; ++q)
      for (double u : {-1.0, 1.0})
        for (double v : {-1.0, 1.0}) {
          Vec3 d = Vec3::Zero();
          d[(q + 1) % 3] = u;
          d[(q + 2) % 3] = v;
          directions.push_back(d.normalized());
        }
    std::vector<LabRecord> rec;
    lab.stiffness(spec, [&](const LabRecord& x) {
      rec.push_back(x);
      const ContactSet& c = lab.simulation().pair_contacts();
      double delta = 0.0;
      for (std::size_t k = 0; k < c.size(); ++k) delta = std::max(delta, c.overlap[k]);
      const double l = 2.0 * r - delta, a = lab.simulation().domain().length[0] / n, rs = 0.5 * r;
      const double kn = 2.0 * estar * std::sqrt(rs * delta), kt = 8.0 * gstar * std::sqrt(rs * delta);
      const double fn = 4.0 / 3.0 * estar * std::sqrt(rs) * std::pow(delta, 1.5);
      const double volume = a * a * a / 4.0;  // per sphere; each contact is shared by two spheres
      Mat3 sigma = Mat3::Zero();
      for (const Vec3& d : directions) sigma += 0.5 * fn * l * d * d.transpose() / volume;
      auto response = [&](const Mat3& eps) {
        Mat3 ds = sigma * eps.trace();
        for (const Vec3& d : directions) {
          const Vec3 en = eps * d;
          const double stretch = d.dot(en);
          const Vec3 df = kn * l * stretch * d + (kt * l - fn) * (en - stretch * d);
          ds += 0.5 * (df * l * d.transpose() - fn * l * d * en.transpose()) / volume;
        }
        return Mat3(0.5 * (ds + ds.transpose()));
      };
      const Mat3 volumetric = Mat3::Identity(), shear = Vec3(1.0, -1.0, 0.0).asDiagonal(),
                 axial = Vec3(0.0, 0.0, 1.0).asDiagonal();
      const double bulk = response(volumetric).trace() / 3.0 / 3.0;
      const Mat3 s = response(shear);
      const double shear_modulus = (s(0, 0) - s(1, 1)) / (2.0 * 2.0);
      const double constrained = response(axial)(2, 2);
      INFO("time_step_safety " << safety << ", pressure " << x.nominal_strain << " Pa, delta " << delta << " m");
      CHECK(x.bulk_modulus == Approx(bulk).epsilon(0.002));
      CHECK(x.shear_modulus == Approx(shear_modulus).epsilon(0.002));
      CHECK(x.constrained_modulus == Approx(constrained).epsilon(0.002));
      // Without the initial-stress terms (C11, C12 only) the lattice moduli differ by order delta / l.
      const double c11 = 4.0 * l * l * (kn + kt) / (a * a * a), c12 = 2.0 * l * l * (kn - kt) / (a * a * a);
      CHECK(x.constrained_modulus == Approx(c11).epsilon(0.01 + 2.0 * delta / l));
      CHECK(x.shear_modulus == Approx(0.5 * (c11 - c12)).epsilon(0.01 + 2.0 * delta / l));
    });
    REQUIRE(rec.size() == 5);
    // Hertz: K ~ sqrt(delta), p ~ delta^(3/2), so every modulus grows as p^(1/3).
    for (double LabRecord::*modulus :
         {&LabRecord::bulk_modulus, &LabRecord::shear_modulus, &LabRecord::constrained_modulus}) {
      double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
      for (const LabRecord& x : rec) {
        const double u = std::log(x.stress_contacts.trace() / 3.0), v = std::log(x.*modulus);
        sx += u;
        sy += v;
        sxx += u * u;
        sxy += u * v;
      }
      const double k = static_cast<double>(rec.size());
      CHECK((k * sxy - sx * sy) / (k * sxx - sx * sx) == Approx(1.0 / 3.0).margin(0.005));
    }
    // The probes return: the cell and the stress are where the last probe started.
    CHECK(lab.simulation().domain().length[0] == Approx(lab.simulation().domain().length[2]).epsilon(1e-12));
  }
}

TEST_CASE("Stiffness of a random packing: isotropic (M = K + 4G/3) and independent of the amplitude",
          "[laboratory][stiffness][slow]") {
  auto run = [](double amplitude) {
    Laboratory lab = make_lab(CellKind::periodic, 300, 17);
    IsotropicSpec iso;
    iso.pressure = 1e5;
    iso.max_inertial_number = 0.1;  // the preparation is not under test
    lab.isotropic(iso, {});
    StiffnessSpec spec;
    spec.pressures = {1e5, 2e5};
    spec.amplitude = amplitude;
    std::vector<LabRecord> rec;
    lab.stiffness(spec, [&](const LabRecord& x) { rec.push_back(x); });
    return rec;
  };
  const std::vector<LabRecord> a = run(1e-6), b = run(1e-7);
  REQUIRE(a.size() == 2);
  for (std::size_t i = 0; i < a.size(); ++i) {
    INFO("point " << i << ": K " << a[i].bulk_modulus << ", G " << a[i].shear_modulus << ", M "
                  << a[i].constrained_modulus);
    CHECK(a[i].constrained_modulus == Approx(a[i].bulk_modulus + 4.0 / 3.0 * a[i].shear_modulus).epsilon(0.05));
    CHECK(b[i].bulk_modulus == Approx(a[i].bulk_modulus).epsilon(0.02));
    CHECK(b[i].shear_modulus == Approx(a[i].shear_modulus).epsilon(0.02));
    CHECK(b[i].constrained_modulus == Approx(a[i].constrained_modulus).epsilon(0.02));
  }
}

TEST_CASE("A loading stage's own time-step factor: dt at that fraction of the stable step, then back",
          "[laboratory][time-step]") {
  // Two specimens prepared alike to the bit; then two oedometer legs, the first with its own
  // factor 0.5 in one of them. The stable estimate is the engine's own (time_step_estimate),
  // re-evaluated every kTimeStepCheckEvery steps, so the ratio holds to the estimate's drift over
  // as many steps.
  auto prepared = [] {
    Laboratory lab = make_lab(CellKind::periodic_lateral, 200, 9);
    IsotropicSpec iso;
    iso.pressure = 1e5;
    iso.max_inertial_number = 0.1;
    lab.isotropic(iso, {});
    return lab;
  };
  Laboratory plain = prepared(), own = prepared();
  REQUIRE(plain.simulation().time_step() == own.simulation().time_step());
  const double base = plain.simulation().config().time_step_safety;
  REQUIRE(base == 0.2);
  LoadingSpec first;
  first.final_strain = 0.01;
  first.record_every = 0.005;
  first.axial_strain_rate = 5.0;  // a nominal rate: the leg's time is the strain over it, for any dt
  LoadingSpec fast = first;
  fast.time_step_safety = 0.5;
  const double t0 = plain.simulation().time();
  const StageSummary a = plain.oedometer(first, {});
  const StageSummary b = own.oedometer(fast, {});
  // The same strain at the same nominal rate: the same time (to one step), in fewer, longer steps.
  CHECK((plain.simulation().time() - t0) == Approx(first.final_strain / first.axial_strain_rate).epsilon(0.01));
  CHECK((own.simulation().time() - t0) == Approx(first.final_strain / first.axial_strain_rate).epsilon(0.01));
  CHECK(static_cast<double>(b.steps) < 0.5 * static_cast<double>(a.steps));
  auto factor = [](Laboratory& lab) {
    return lab.simulation().time_step() / lab.simulation().time_step_estimate().stable();
  };
  CHECK(factor(plain) == Approx(0.2).epsilon(0.02));
  CHECK(factor(own) == Approx(0.5).epsilon(0.02));
  // The next leg, without a factor of its own, returns to the simulation's at its start.
  LoadingSpec second = first;
  second.final_strain = 0.012;
  own.oedometer(second, {});
  CHECK(own.simulation().config().time_step_safety == base);
  CHECK(factor(own) == Approx(0.2).epsilon(0.02));
  // A stage whose own factor is the simulation's changes nothing, bit for bit.
  Laboratory same = prepared();
  LoadingSpec explicit_base = first;
  explicit_base.time_step_safety = base;
  same.oedometer(explicit_base, {});
  const Particles &p = plain.simulation().particles(), &q = same.simulation().particles();
  bool identical = true;
  for (std::size_t i = 0; i < p.size(); ++i) identical = identical && p.position[i] == q.position[i];
  CHECK(identical);
  CHECK(same.simulation().time_step() == plain.simulation().time_step());
}
