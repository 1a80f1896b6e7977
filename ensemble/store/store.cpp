#include "ensemble/store/store.hpp"

#include "engine/core/error.hpp"
#include "engine/core/physics_version.hpp"
#include "ensemble/io/provenance.hpp"
#include "ensemble/store/queries.hpp"
#include "ensemble/study/growth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace sdem {
namespace {

std::string hash_text(const std::string& s) {
  // FNV-1a 64: identifies the spec; equality of the spec text itself is what is checked.
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// Fault injection for the crash tests: SDEM_TEST_CRASH_IN_WRITE=N ends the process in the middle
// of the N-th realisation's transaction, as a kill -9 would.
int crash_in_write() {
  const char* v = std::getenv("SDEM_TEST_CRASH_IN_WRITE");
  return v ? std::atoi(v) : 0;
}

}  // namespace

ResultStore::ResultStore(const std::string& path, const StudySpec& spec, std::vector<StudyCase>& cases, bool start_new)
    : lock_((refuse_if_in_use(path),
             refuse_unless_sdem(path, inspect_database(path), start_new ? "not deleted" : "not changed"), path)) {
  // Everything is checked read-only before anything is written or deleted: once before the lock
  // file is made (a foreign file gets no lock file beside it), then again under the lock.
  const DatabaseFacts facts = inspect_database(path);
  refuse_unless_sdem(path, facts, start_new ? "not deleted" : "not changed");
  const std::string text = to_json(spec).dump();
  for (const Stage& st : spec.stages) stage_types_.emplace_back(stage_type(st));
  if (start_new) {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(path + std::string(suffix));
  } else if (facts.sdem) {
    if (facts.version != kSchemaVersion)
      throw InputError(path + ": schema version " + std::to_string(facts.version) +
                       " (an older sdem), this sdem writes " + std::to_string(kSchemaVersion) +
                       "; give another --db, or --new to replace it");
    if (!facts.spec.empty() && facts.physics != kPhysicsVersion)
      throw InputError(path + ": written with physics identity " + std::to_string(facts.physics) + ", this build has " +
                       std::to_string(kPhysicsVersion) +
                       " (the laws or the integrator changed on purpose): its results "
                       "would mix; give another --db, or --new to start again");
    if (!facts.spec.empty()) {
      const std::string stored = upgrade_stored_study(facts.spec);
      if (stored != text) {
        const StudyComparison c = compare_studies(nlohmann::json::parse(stored), nlohmann::json::parse(text));
        if (c.kind == StudyComparison::Kind::different)
          throw InputError(path + ": this database holds the results of a different study: " + c.refusal +
                           "; give another --db, or --new to replace it");
        growth_ = c.change;
        previous_ = stored;
      }
    }
  }
  text_ = text;
  db_ = std::make_unique<sql::Database>(path);
  db_->exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;");
  db_->exec(schema_sql());
  db_->exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  sql::Statement q(*db_, "SELECT spec FROM study WHERE id = 1");
  if (q.step()) {
    // A case keeps the index the database gave it; the cases a grown sweep adds take the next.
    const std::vector<std::pair<int, nlohmann::json>> stored = case_parameters(*db_);
    keep_case_indices(cases, stored);
    std::set<int> known;
    for (const auto& [index, parameters] : stored) known.insert(index);
    for (const StudyCase& sc : cases)
      if (!known.count(sc.index)) new_cases_.emplace_back(sc.index, sc.parameters.dump());
    return;
  }
  sql::Transaction t(*db_);
  sql::Statement ins(*db_, "INSERT INTO study VALUES (1, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, spec.name)
      .bind(2, text)
      .bind(3, hash_text(text))
      .bind(4, std::string(SDEM_VERSION))
      .bind(5, kPhysicsVersion)
      .bind(6, now_utc())
      .run();
  sql::Statement c(*db_, "INSERT INTO cases VALUES (?, ?)");
  for (const StudyCase& sc : cases) c.bind(1, sc.index).bind(2, sc.parameters.dump()).run();
  t.commit();
}

ResultStore::~ResultStore() {
  // Fold the WAL back and leave WAL mode: a finished database is one self-contained file, which
  // readers open without creating -wal/-shm files (so also from read-only media). The next
  // run switches WAL on again. Fails harmlessly while a reader is connected.
  if (db_) sqlite3_exec(db_->handle(), "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr);
}

std::set<std::pair<int, int>> ResultStore::finished() {
  std::set<std::pair<int, int>> out;
  sql::Statement q(*db_, "SELECT case_index, replicate FROM realisations");
  while (q.step()) out.insert({static_cast<int>(q.column_int(0)), static_cast<int>(q.column_int(1))});
  return out;
}

void ResultStore::write(int case_index, int replicate, std::uint64_t seed, const RealisationResult* result,
                        const std::string& error, double seconds) {
  ++writes_;
  const int crash = crash_in_write();
  sql::Transaction t(*db_);
  if (result) {
    sql::Statement rec(*db_, "INSERT INTO records VALUES (?, ?, ?, ?, ?, ?, ?)");
    sql::Statement hist(*db_, "INSERT INTO histograms VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    for (std::size_t i = 0; i < result->records.size(); ++i) {
      const LabRecord& r = result->records[i];
      for (const RecordQuantity& q : record_quantities()) {
        const double value = q.read(r);
        if (!std::isnan(value))  // quantities of another kind of stage (the moduli) are not stored
          rec.bind(1, case_index)
              .bind(2, replicate)
              .bind(3, static_cast<int>(i))
              .bind(4, r.stage_index)
              .bind(5, r.nominal_strain)
              .bind(6, q.name)
              .bind(7, value)
              .run();
      }
      for (std::size_t b = 0; b < r.cases.bin_count.size(); ++b)
        hist.bind(1, case_index)
            .bind(2, replicate)
            .bind(3, static_cast<int>(i))
            .bind(4, static_cast<int>(b))
            .bind(5, r.cases.bin_min + b * r.cases.bin_width)
            .bind(6, r.cases.bin_min + (b + 1) * r.cases.bin_width)
            .bind(7, static_cast<std::int64_t>(r.cases.bin_count[b]))
            .bind(8, r.cases.bin_mean_force[b])
            .run();
      if (crash == writes_ && i == result->records.size() / 2) std::_Exit(9);  // test: killed mid-transaction
    }
    sql::Statement sc(*db_, "INSERT INTO scalars VALUES (?, ?, ?, ?)");
    for (const auto& [name, value] : realisation_scalars(*result))
      sc.bind(1, case_index).bind(2, replicate).bind(3, name).bind(4, value).run();
    sql::Statement cost(*db_, "INSERT INTO stage_costs VALUES (?, ?, ?, ?, ?, ?)");
    for (std::size_t k = 0; k < result->stages.size() && k < stage_types_.size(); ++k)
      cost.bind(1, case_index)
          .bind(2, replicate)
          .bind(3, static_cast<int>(k))
          .bind(4, stage_types_[k])
          .bind(5, static_cast<std::int64_t>(result->stages[k].steps))
          .bind(6, k < result->stage_seconds.size() ? result->stage_seconds[k] : 0.0)
          .run();
  }
  std::uint64_t steps = 0;
  if (result)
    for (const StageSummary& s : result->stages) steps += s.steps;
  sql::Statement st(*db_, "INSERT INTO realisations VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  st.bind(1, case_index).bind(2, replicate).bind(3, std::string(result ? "done" : "failed"));
  if (result)
    st.bind_null(4);
  else
    st.bind(4, error);
  st.bind(5, static_cast<std::int64_t>(seed))
      .bind(6, seconds)
      .bind(7, static_cast<std::int64_t>(steps))
      .bind(8, now_utc())
      .run();
  t.commit();
}

std::int64_t ResultStore::begin_run(const RunStart& run) {
  if (growth_.empty()) return sdem::begin_run(*db_, run);
  // The run's row, the grown study and the record of the change, all or nothing: a kill before
  // the commit leaves the stored study as it was, and the next run grows it again.
  sql::Transaction t(*db_);
  const std::int64_t id = sdem::begin_run(*db_, run);
  sql::Statement uid(*db_, "SELECT uid FROM runs WHERE run_id = ?");
  uid.bind(1, id);
  uid.step();
  const std::string run_uid = uid.column_text(0);
  sql::Statement(*db_, "UPDATE study SET spec = ?, hash = ? WHERE id = 1")
      .bind(1, text_)
      .bind(2, hash_text(text_))
      .run();
  sql::Statement(*db_, "INSERT INTO study_changes (run_uid, changed, change, previous_spec) VALUES (?, ?, ?, ?)")
      .bind(1, run_uid)
      .bind(2, now_utc())
      .bind(3, growth_)
      .bind(4, previous_)
      .run();
  sql::Statement ins(*db_, "INSERT INTO cases VALUES (?, ?)");
  for (const auto& [index, parameters] : new_cases_) ins.bind(1, index).bind(2, parameters).run();
  t.commit();
  return id;
}

void ResultStore::end_run(std::int64_t run_id, int exit_status) { sdem::end_run(*db_, run_id, exit_status); }

}  // namespace sdem
