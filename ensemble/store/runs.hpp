#pragma once
/// The `runs` table: one row per `sdem run` or `sdem merge` that wrote a database (build,
/// machine, command, start, end, exit status).
#include "ensemble/store/sqlite.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace sdem {

/// What a `runs` row says as a run begins (the store adds the build, the machine and the start).
struct RunStart {
  std::string kind = "run";  ///< "run" or "merge"
  std::string command;       ///< the command line
  int threads = 0;           ///< realisations run at once
  std::string shard;         ///< "K/N"; empty when not sharded
};

/// Inserts a run's row (ended and exit_status NULL until end_run) and returns its id.
std::int64_t begin_run(sql::Database& db, const RunStart& run);
/// Writes the end time and exit status (kExitOk...) of the row begin_run made.
void end_run(sql::Database& db, std::int64_t run_id, int exit_status);

/// One row of the `runs` table; the optional fields are empty (or -1) where the row has NULL.
struct RunRecord {
  std::int64_t id = 0;
  std::string kind, sdem_version, host, cpu, command, started;
  int cores = 0, threads = 0;
  std::string ended;     ///< empty: still running, or killed
  std::string shard;     ///< empty: not sharded
  int exit_status = -1;  ///< -1: still running, or killed
  std::string source;    ///< empty: this database's own run
};
/// The `runs` rows in the order they were written (empty for a database written before the table).
std::vector<RunRecord> read_runs(sql::Database& db);
/// "exit 0", "interrupted (exit 3)", "no end recorded (killed, or still running)", ...
std::string describe_exit(const RunRecord& run);

}  // namespace sdem
