#include "ensemble/store/merge.hpp"

#include "engine/core/error.hpp"
#include "engine/core/physics_version.hpp"
#include "ensemble/store/queries.hpp"
#include "ensemble/store/store.hpp"
#include "ensemble/study/growth.hpp"
#include "ensemble/study/reader.hpp"

#include <filesystem>
#include <system_error>

namespace sdem {
namespace {

MergeOutcome copy_shards(sql::Database& db, const std::vector<std::string>& inputs);

// The study of the merged database: shards of one study may stand at different stages of its
// growth (docs/STUDY.md, "Growing a study"); the merge holds the largest, the one every other
// input's study grew into. Inputs of two studies are refused, naming the pointer where they differ.
// An input's cases table: index and parameters.
std::vector<std::pair<int, nlohmann::json>> stored_case_parameters(const std::string& path) {
  auto db = open_results(path);
  return case_parameters(*db);
}

std::size_t merged_study(const std::vector<std::string>& inputs, const std::vector<std::string>& texts) {
  std::vector<nlohmann::json> docs;
  for (const std::string& t : texts) docs.push_back(nlohmann::json::parse(t));
  for (std::size_t i = 1; i < docs.size(); ++i)
    if (const std::string where = difference_beyond_growth(docs.front(), docs[i]); !where.empty())
      throw InputError(inputs[i] + ": holds the results of a different study than " + inputs.front() +
                       " (their stored studies differ at " + where + "); merge only shards of one study");
  // One study at several stages of its growth: the merge holds the largest (every count the
  // largest of the inputs'; the notes of the first input that has them all).
  for (std::size_t i = 0; i < docs.size(); ++i) {
    bool largest = true;
    for (std::size_t j = 0; j < docs.size() && largest; ++j)
      largest = compare_studies(docs[j], docs[i]).kind != StudyComparison::Kind::different;
    if (largest) return i;
  }
  throw InputError(inputs.front() +
                   ": the inputs hold one study grown in two directions (one has more realisations, another a "
                   "larger stopping/max_realisations); run each shard at the grown study before merging");
}

}  // namespace

MergeOutcome merge_databases(const std::string& out, const std::vector<std::string>& inputs,
                             const std::string& command) {
  if (inputs.empty()) throw InputError("merge: give at least one input database");
  std::vector<std::string> texts;  // each input's stored study
  for (const std::string& in : inputs) {
    std::error_code ec;  // a file that does not exist is not the other one
    if (std::filesystem::equivalent(in, out, ec))
      throw InputError(in + ": is the output database itself; merge the shards into another file (OUT)");
    auto db = open_results(in);
    const DatabaseFacts facts = inspect_database(in);
    if (facts.physics != kPhysicsVersion)
      throw InputError(in + ": written with physics identity " + std::to_string(facts.physics) + ", this build has " +
                       std::to_string(kPhysicsVersion) +
                       ": results of two physics would mix; merge with the sdem that wrote it");
    sql::Statement q(*db, "SELECT spec FROM study WHERE id = 1");
    if (!q.step()) throw InputError(in + ": holds no study");
    texts.push_back(upgrade_stored_study(q.column_text(0)));
  }
  const std::size_t largest = merged_study(inputs, texts);
  const std::string& spec_text = texts[largest];
  std::vector<std::string> errors;
  const StudySpec spec = parse_study(nlohmann::json::parse(spec_text), errors);
  if (!errors.empty()) throw InputError(inputs.front() + ": the stored study does not parse: " + errors.front());
  std::vector<StudyCase> cases = expand_cases(spec);
  keep_case_indices(cases, stored_case_parameters(inputs[largest]));  // the indices the shards gave them
  for (const std::string& in : inputs)
    for (const auto& [index, parameters] : stored_case_parameters(in))
      if (index >= static_cast<int>(cases.size()) || cases[index].parameters != parameters)
        throw InputError(in + ": its case " + std::to_string(index) + " " + parameters.dump() + " is case " +
                         (index < static_cast<int>(cases.size()) ? cases[index].parameters.dump() : "none") + " in " +
                         inputs[largest] + "; merge only shards of one study");
  ResultStore store(out, spec, cases, false);  // refuses an OUT of another study
  sql::Database& db = store.database();
  RunStart row;
  row.kind = "merge";
  row.command = command.empty() ? "sdem merge " + out : command;
  const std::int64_t run_id = store.begin_run(row);
  try {
    const MergeOutcome result = copy_shards(db, inputs);
    store.end_run(run_id, kExitOk);
    return result;
  } catch (...) {
    store.end_run(run_id, exit_code_of_current_exception());
    throw;
  }
}

namespace {

MergeOutcome copy_shards(sql::Database& db, const std::vector<std::string>& inputs) {
  MergeOutcome result;
  for (const std::string& in : inputs) {
    sql::Statement attach(db, "ATTACH DATABASE ? AS src");
    attach.bind(1, in).run();
    {
      sql::Transaction t(db);
      db.exec(
          "CREATE TEMP TABLE fresh AS SELECT case_index, replicate FROM src.realisations "
          "EXCEPT SELECT case_index, replicate FROM main.realisations");
      {
        sql::Statement counts(db, "SELECT (SELECT COUNT(*) FROM fresh), (SELECT COUNT(*) FROM src.realisations)");
        counts.step();
        result.added += static_cast<int>(counts.column_int(0));
        result.duplicates += static_cast<int>(counts.column_int(1) - counts.column_int(0));
      }  // finalised before the table is dropped
      for (const char* table : {"realisations", "records", "histograms", "scalars", "stage_costs"}) {
        if (!sql::has_table(db, table, "src")) continue;  // stage_costs: a shard written before sdem kept it
        db.exec(std::string("INSERT INTO main.") + table + " SELECT s.* FROM src." + table +
                " s JOIN fresh f ON f.case_index = s.case_index AND f.replicate = s.replicate");
      }
      db.exec("DROP TABLE fresh");
      // The shards' provenance; rows already here (the same shard merged twice) are kept once.
      if (sql::has_table(db, "runs", "src")) {
        sql::Statement copy(db,
                            "INSERT OR IGNORE INTO main.runs (uid, kind, sdem_version, host, cpu, cores, command, "
                            "started, ended, threads, shard, exit_status, source) "
                            "SELECT uid, kind, sdem_version, host, cpu, cores, command, started, ended, threads, "
                            "shard, exit_status, COALESCE(source, ?) FROM src.runs ORDER BY run_id");
        copy.bind(1, in).run();
      }
      // How each shard's study grew, once per change (the same shard merged twice, or two merges).
      if (sql::has_table(db, "study_changes", "src"))
        db.exec(
            "INSERT OR IGNORE INTO main.study_changes (run_uid, changed, change, previous_spec) "
            "SELECT run_uid, changed, change, previous_spec FROM src.study_changes ORDER BY change_id");
      t.commit();
    }
    db.exec("DETACH DATABASE src");
  }
  return result;
}

}  // namespace

}  // namespace sdem
