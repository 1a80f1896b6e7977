#include "ensemble/store/runs.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/provenance.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <chrono>

namespace sdem {

std::int64_t begin_run(sql::Database& db, const RunStart& run) {
  const MachineInfo m = this_machine();
  const std::string started = now_utc();
  const auto ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  const std::string uid = m.host + ":" + std::to_string(::getpid()) + ":" + std::to_string(ns);
  sql::Statement ins(db,
                     "INSERT INTO runs (uid, kind, sdem_version, host, cpu, cores, command, started, threads, shard) "
                     "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, uid)
      .bind(2, run.kind)
      .bind(3, version_line())
      .bind(4, m.host)
      .bind(5, m.cpu)
      .bind(6, m.cores)
      .bind(7, run.command)
      .bind(8, started)
      .bind(9, run.threads);
  if (run.shard.empty())
    ins.bind_null(10);
  else
    ins.bind(10, run.shard);
  ins.run();
  return sqlite3_last_insert_rowid(db.handle());
}

void end_run(sql::Database& db, std::int64_t run_id, int exit_status) {
  sql::Statement up(db, "UPDATE runs SET ended = ?, exit_status = ? WHERE run_id = ?");
  up.bind(1, now_utc()).bind(2, exit_status).bind(3, run_id).run();
}

std::vector<RunRecord> read_runs(sql::Database& db) {
  std::vector<RunRecord> out;
  if (!sql::has_table(db, "runs")) return out;
  sql::Statement q(db,
                   "SELECT run_id, kind, sdem_version, host, cpu, cores, command, started, ended, threads, shard, "
                   "exit_status, source FROM runs ORDER BY run_id");
  while (q.step()) {
    RunRecord r;
    r.id = q.column_int(0);
    r.kind = q.column_text(1);
    r.sdem_version = q.column_text(2);
    r.host = q.column_text(3);
    r.cpu = q.column_text(4);
    r.cores = static_cast<int>(q.column_int(5));
    r.command = q.column_text(6);
    r.started = q.column_text(7);
    if (!q.column_is_null(8)) r.ended = q.column_text(8);
    r.threads = static_cast<int>(q.column_int(9));
    if (!q.column_is_null(10)) r.shard = q.column_text(10);
    if (!q.column_is_null(11)) r.exit_status = static_cast<int>(q.column_int(11));
    if (!q.column_is_null(12)) r.source = q.column_text(12);
    out.push_back(std::move(r));
  }
  return out;
}

std::string describe_exit(const RunRecord& run) {
  switch (run.exit_status) {
    case -1:
      return "no end recorded (killed, or still running)";
    case kExitOk:
      return "exit 0";
    case kExitFailure:
      return "failures (exit 1)";
    case kExitBadInput:
      return "bad input (exit 2)";
    case kExitInterrupted:
      return "interrupted, resumable (exit 3)";
    default:
      return "exit " + std::to_string(run.exit_status);
  }
}

}  // namespace sdem
