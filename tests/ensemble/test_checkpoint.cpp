// Checkpoints in process: a realisation interrupted at random moments (a timer thread sets the
// interrupt flag, as SIGTERM does) and resumed again and again ends with records bit for bit those
// of an uninterrupted run, in every kind of stage and cell: the isotropic stage, strain- and
// stress-ended legs that load and unload, a leg at its own time-step factor, the triaxial servo, the stiffness stage,
// walls, periodic-lateral and fully periodic cells. And the checkpoint file's checks: another study, another
// realisation, damage and truncation are each refused with a warning.
#include "engine/core/error.hpp"
#include "ensemble/realisation/checkpoint.hpp"
#include "ensemble/realisation/realisation.hpp"
#include "ensemble/study/reader.hpp"

#include <catch2/catch.hpp>

#include <cstdio>

#include <optional>

#include <sstream>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <thread>

using namespace sdem;

namespace {

namespace fs = std::filesystem;

std::string scratch_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("sdem_ckpt_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  return p.string();
}

// Same bits, NaN included.
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void require_same(const RealisationResult& a, const RealisationResult& b) {
  REQUIRE(a.records.size() == b.records.size());
  for (std::size_t i = 0; i < a.records.size(); ++i) {
    const LabRecord &x = a.records[i], &y = b.records[i];
    INFO("record " << i << " stage " << x.stage << " x " << x.nominal_strain);
    CHECK(x.stage == y.stage);
    CHECK(x.stage_index == y.stage_index);
    CHECK(x.step == y.step);
    for (auto f :
         {&LabRecord::nominal_strain, &LabRecord::axial_strain, &LabRecord::volumetric_strain, &LabRecord::porosity,
          &LabRecord::unbalanced, &LabRecord::kinetic_energy, &LabRecord::inertial_number, &LabRecord::largest_overlap,
          &LabRecord::bulk_modulus, &LabRecord::shear_modulus, &LabRecord::constrained_modulus, &LabRecord::time})
      CHECK(same(x.*f, y.*f));
    for (int k = 0; k < 9; ++k) {
      CHECK(same(x.stress_contacts.data()[k], y.stress_contacts.data()[k]));
      CHECK(same(x.stress_walls.data()[k], y.stress_walls.data()[k]));
    }
    CHECK(x.cases.count == y.cases.count);
    CHECK(x.cases.bin_count == y.cases.bin_count);
    CHECK(x.coordination.contacts == y.coordination.contacts);
  }
  REQUIRE(a.stages.size() == b.stages.size());
  for (std::size_t i = 0; i < a.stages.size(); ++i) {
    CHECK(a.stages[i].steps == b.stages[i].steps);
    CHECK(same(a.stages[i].peak_inertial_number, b.stages[i].peak_inertial_number));
    CHECK(same(a.stages[i].peak_overlap, b.stages[i].peak_overlap));
  }
  CHECK(same(a.peak_overlap, b.peak_overlap));
}

// Runs the realisation with checkpoints, interrupted and resumed ten times, then to its end:
// alternately after a random wall-clock delay (3 to 15 % of `seconds`, an uninterrupted run's
// time) and at the first safe point after the 1st to 3rd record of the session, so the stops fall
// in every stage. Collects the stages whose records a resumed session emitted.
RealisationResult run_interrupted(const StudySpec& spec, double seconds, const std::string& dir, unsigned seed,
                                  int* interruptions, std::set<int>* resumed_in) {
  std::atomic<bool> flag{false};
  CheckpointSettings s;
  s.directory = dir;
  s.interrupt = &flag;
  s.study = "test";
  std::mt19937 random(seed);
  for (int attempt = 0;; ++attempt) {
    flag = false;
    const bool last = attempt == 10, by_time = attempt % 2 == 0;
    // Short enough that a session rarely finishes what is left (a stop after records can take
    // most of a stage with few records, e.g. the stiffness stage's two pressures).
    const auto delay = std::chrono::duration<double>(seconds * (0.03 + 0.12 * (random() % 1000) / 1000.0));
    const int stop_record = 1 + static_cast<int>(random() % 3);
    int records = 0;
    auto on_record = [&](const LabRecord& r) {
      if (*interruptions > 0) resumed_in->insert(r.stage_index);
      if (!last && !by_time && ++records == stop_record) flag = true;
    };
    std::atomic<bool> finished{false};
    std::thread timer([&] {
      const auto until = std::chrono::steady_clock::now() + delay;
      while (by_time && !last && !finished && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (by_time && !last && !finished) flag = true;
    });
    // A session resumes exactly when a checkpoint is there (an interruption inside a stiffness
    // stage, between two resumable points, stops without writing one).
    const bool saved = fs::exists(checkpoint_path(s, CheckpointKey{0, 0, 7}));
    try {
      RealisationResult r = run_realisation(spec, 7, 0, 0, on_record, &s);
      finished = true;
      timer.join();
      CHECK((r.resumed_stage >= 0) == saved);
      return r;
    } catch (const Interrupted&) {
      finished = true;
      timer.join();
      ++*interruptions;
    }
  }
}

StudySpec study(const std::string& text) {
  std::vector<StudyCase> cases;
  read_study_text(text, "test", &cases);
  return cases.at(0).spec;
}

}  // namespace

TEST_CASE("A realisation interrupted at random moments and resumed gives the uninterrupted bits",
          "[checkpoint][resume]") {
  const std::string common = R"(
    "seed": 7, "realisations": 1,
    "material": {"youngs_modulus": 5e8, "friction": 0.3, "restitution": 0.5},
    "particles": {"count": 50, "radius": {"distribution": "gaussian", "mean": 0.005, "relative_sd": 0.2}},
    "roughness": {"relative": 0.002},
    "contact": {"normal": "rough-gw"},)";
  const std::vector<std::pair<std::string, std::string>> studies = {
      {"periodic: stiffness, triaxial loading and unloading to a stress", R"({"name": "p",)" + common + R"(
        "specimen": {"cell": "periodic", "aspect": [1, 1, 1], "solid_fraction": 0.3},
        "stages": [
          {"type": "isotropic", "pressure": 1e5, "max_inertial_number": 0.1},
          {"type": "stiffness", "pressures": [1e5, 2e5], "unbalanced": 1e-6},
          {"type": "triaxial", "confining": 1e5, "final_strain": 0.01, "record_every": 0.002},
          {"type": "triaxial", "confining": 1e5, "final_axial_stress": 1.2e5, "record_every": 0.002}]})"},
      {"walls: oedometer loading at its own time-step factor and unloading to a strain",
       R"({"name": "w",)" + common + R"(
        "specimen": {"cell": "walls", "aspect": [1, 1, 2], "solid_fraction": 0.3},
        "stages": [
          {"type": "isotropic", "pressure": 1e5, "max_inertial_number": 0.1},
          {"type": "oedometer", "final_strain": 0.01, "record_every": 0.002, "time_step_safety": 0.5},
          {"type": "oedometer", "final_strain": 0.004, "record_every": 0.002}]})"},
      {"periodic-lateral: triaxial", R"({"name": "l",)" + common + R"(
        "specimen": {"cell": "periodic-lateral", "aspect": [1, 1, 2], "solid_fraction": 0.3},
        "stages": [
          {"type": "isotropic", "pressure": 1e5, "max_inertial_number": 0.1},
          {"type": "triaxial", "confining": 1e5, "final_strain": 0.01, "record_every": 0.002}]})"}};
  for (const auto& [what, text] : studies) {
    INFO(what);
    const StudySpec spec = study(text);
    const auto t0 = std::chrono::steady_clock::now();
    const RealisationResult reference = run_realisation(spec, 7, 0, 0);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Every chain of sessions must end with the reference's bits. A chain's stops are random in
    // time, and a delay can outlast what is left of the run: a chain that ended after fewer than
    // three interruptions, or without resumed sessions in every stage, is run again (a new
    // chain, new delays) up to five times, so that the coverage does not depend on the
    // machine's speed.
    int interruptions = 0;
    std::set<int> stages;
    for (int chain = 0; chain < 5 && (interruptions < 3 || stages.size() != spec.stages.size()); ++chain) {
      const std::string dir = scratch_dir("resume");
      interruptions = 0;
      stages.clear();
      const RealisationResult resumed =
          run_interrupted(spec, seconds, dir, static_cast<unsigned>(::getpid()) + 7919u * static_cast<unsigned>(chain),
                          &interruptions, &stages);
      INFO("chain " << chain << ": " << interruptions << " interruptions");
      require_same(reference, resumed);
      // The stages' seconds, each summed over the sessions it ran in, partition the realisation's.
      REQUIRE(resumed.stage_seconds.size() == spec.stages.size());
      double stage_sum = 0.0;
      for (double t : resumed.stage_seconds) {
        CHECK(t > 0.0);
        stage_sum += t;
      }
      CHECK(stage_sum <= resumed.seconds * (1.0 + 1e-9));
      CHECK(stage_sum >= 0.95 * resumed.seconds - 0.01);
      fs::remove_all(dir);
    }
    INFO(interruptions << " interruptions");
    CHECK(interruptions >= 3);
    CHECK(stages.size() == spec.stages.size());  // resumed sessions recorded in every stage
  }
}

TEST_CASE("A checkpoint of another study or realisation, a damaged or a truncated one is refused", "[checkpoint]") {
  CheckpointSettings s;
  s.directory = scratch_dir("refused");
  s.study = "study A";
  const CheckpointKey key{1, 2, 3};
  write_checkpoint(s, key, "payload bytes");
  REQUIRE(read_checkpoint(s, key) == std::optional<std::string>("payload bytes"));
  CheckpointSettings other = s;
  other.study = "study B";
  CHECK(!read_checkpoint(other, key));
  // Another realisation's file under this one's name.
  fs::copy_file(checkpoint_path(s, key), checkpoint_path(s, {1, 3, 3}));
  CHECK(!read_checkpoint(s, {1, 3, 3}));
  const std::string path = checkpoint_path(s, key);
  const auto size = fs::file_size(path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size - 12));
    f.put('#');
  }
  CHECK(!read_checkpoint(s, key));
  write_checkpoint(s, key, "payload bytes");
  fs::resize_file(path, size - 3);
  CHECK(!read_checkpoint(s, key));
  remove_checkpoint(s, key);
  CHECK(!fs::exists(path));
  CHECK(remove_checkpoints(s.directory) == 1);  // the copy
  CHECK(!fs::exists(s.directory));
}

namespace {

// FNV-1a 64 of the checkpoint's body, written here from its definition (the file's checksum).
std::uint64_t fnv1a_64(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The file with one header byte changed and its checksum made right again, so that only the
// header's own checks can refuse it; what read_checkpoint printed to stderr.
std::string forge_and_read(const CheckpointSettings& s, const CheckpointKey& key, std::size_t offset,
                           std::optional<std::string>* result) {
  const std::string path = checkpoint_path(s, key);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream b;
    b << in.rdbuf();
    bytes = b.str();
  }
  bytes[offset] = static_cast<char>(bytes[offset] ^ 0x01);
  std::string body = bytes.substr(0, bytes.size() - 8);
  const std::uint64_t sum = fnv1a_64(body);
  body.append(reinterpret_cast<const char*>(&sum), 8);  // little-endian, as the archive writes it
  std::ofstream(path, std::ios::binary | std::ios::trunc) << body;
  const std::string log = (fs::path(s.directory) / "stderr.txt").string();
  std::fflush(stderr);
  const int saved = ::dup(2);
  FILE* f = std::fopen(log.c_str(), "w");
  ::dup2(::fileno(f), 2);
  *result = read_checkpoint(s, key);
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::fclose(f);
  std::ifstream in(log);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST_CASE("A checkpoint of another format, physics identity or build is refused, naming which", "[checkpoint]") {
  CheckpointSettings s;
  s.directory = scratch_dir("identity");
  s.study = "study A";
  const CheckpointKey key{0, 1, 7};
  // Layout: magic (8 bytes), format (u32), physics identity (int), build (u64 length, text), ...
  const struct {
    std::size_t offset;
    const char* reason;
  } cases[] = {{8, "another checkpoint format"}, {12, "another physics identity"}, {24, "written by another build"}};
  for (const auto& c : cases) {
    INFO(c.reason);
    write_checkpoint(s, key, "payload bytes");
    REQUIRE(read_checkpoint(s, key) == std::optional<std::string>("payload bytes"));
    std::optional<std::string> got;
    const std::string said = forge_and_read(s, key, c.offset, &got);
    CHECK_FALSE(got);
    CHECK_THAT(said, Catch::Contains(c.reason));
    CHECK_THAT(said, Catch::Contains("starts again"));
  }
  // The same forging at a byte no check reads (inside the payload) is accepted: the checksum is right.
  write_checkpoint(s, key, "payload bytes");
  const std::size_t size = fs::file_size(checkpoint_path(s, key));
  std::optional<std::string> got;
  forge_and_read(s, key, size - 8 - 1, &got);
  CHECK(got == std::optional<std::string>("payload byter"));
  remove_checkpoints(s.directory);
}
