#include "ensemble/store/schema.hpp"

namespace sdem {
namespace {

const char* kSchema = R"SQL(
CREATE TABLE IF NOT EXISTS study (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  name TEXT NOT NULL,
  spec TEXT NOT NULL,          -- the normalised study (JSON)
  hash TEXT NOT NULL,          -- hash of spec
  sdem_version TEXT NOT NULL,
  physics INTEGER NOT NULL,    -- kPhysicsVersion of the build that wrote it
  created TEXT NOT NULL
) STRICT;
CREATE TABLE IF NOT EXISTS cases (
  case_index INTEGER PRIMARY KEY,
  parameters TEXT NOT NULL     -- JSON object {pointer: value}
) STRICT;
CREATE TABLE IF NOT EXISTS realisations (
  case_index INTEGER NOT NULL REFERENCES cases(case_index),
  replicate INTEGER NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('done', 'failed')),
  error TEXT,
  seed INTEGER NOT NULL,
  seconds REAL NOT NULL,
  steps INTEGER NOT NULL,
  finished TEXT NOT NULL,
  PRIMARY KEY (case_index, replicate)
) STRICT;
CREATE TABLE IF NOT EXISTS records (
  case_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  record_index INTEGER NOT NULL,
  stage INTEGER NOT NULL,      -- index of the stage in the study's stages (0 = isotropic)
  x REAL NOT NULL,             -- grid point: axial strain since the first loading stage, cumulative
  quantity TEXT NOT NULL,
  value REAL NOT NULL,
  PRIMARY KEY (case_index, replicate, record_index, quantity)
) STRICT;
CREATE TABLE IF NOT EXISTS histograms (
  case_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  record_index INTEGER NOT NULL,
  bin INTEGER NOT NULL,
  lower REAL NOT NULL,         -- delta / sigma
  upper REAL NOT NULL,
  count INTEGER NOT NULL,
  mean_force REAL NOT NULL,    -- N
  PRIMARY KEY (case_index, replicate, record_index, bin)
) STRICT;
-- One row per `sdem run` (and `sdem merge`) that wrote to this database; merge copies the
-- shards' rows (source = the shard database). Added in schema 2 without a version change: a
-- database written before has no rows for its earlier runs.
CREATE TABLE IF NOT EXISTS runs (
  run_id INTEGER PRIMARY KEY,
  uid TEXT NOT NULL UNIQUE,    -- host, pid and start time: a merge never copies a row twice
  kind TEXT NOT NULL CHECK (kind IN ('run', 'merge')),
  sdem_version TEXT NOT NULL,  -- what `sdem --version` prints: version, commit, compiler, flags
  host TEXT NOT NULL,
  cpu TEXT NOT NULL,           -- model name
  cores INTEGER NOT NULL,      -- hardware threads the process could use
  command TEXT NOT NULL,       -- the command line, quoted as a shell re-runs it
  started TEXT NOT NULL,       -- UTC, ISO 8601
  ended TEXT,                  -- NULL: still running, or killed before it could write
  threads INTEGER NOT NULL,    -- realisations run at once (0 for a merge)
  shard TEXT,                  -- 'K/N', NULL when not sharded
  exit_status INTEGER,         -- 0 ok, 1 failures, 2 bad input, 3 interrupted; NULL as ended
  source TEXT                  -- rows copied by merge: the database they were copied from
) STRICT;
CREATE TABLE IF NOT EXISTS scalars (
  case_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  name TEXT NOT NULL,
  value REAL NOT NULL,
  PRIMARY KEY (case_index, replicate, name)
) STRICT;
-- Where a realisation's time went: one row per stage of a done realisation. Added in schema 2
-- without a version change, as `runs` was: a database written before has no rows (and, until a
-- run writes to it, no table).
CREATE TABLE IF NOT EXISTS stage_costs (
  case_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  stage INTEGER NOT NULL,      -- index of the stage in the study's stages (0 = the first)
  type TEXT NOT NULL,          -- the stage's type: isotropic, oedometer, triaxial, stiffness
  steps INTEGER NOT NULL,      -- time steps of the stage
  seconds REAL NOT NULL,       -- wall-clock time of the stage, over every session of a resumed one [s]
  PRIMARY KEY (case_index, replicate, stage)
) STRICT;
-- How the stored study grew (docs/STUDY.md, "Growing a study"): one row per run that raised a
-- count or edited the notes of the study this database holds, with the text it replaced. Added in
-- schema 2 without a version change, as `runs` was: a database whose study never grew has no rows.
CREATE TABLE IF NOT EXISTS study_changes (
  change_id INTEGER PRIMARY KEY,
  run_uid TEXT NOT NULL,       -- runs.uid of the run that made the change
  changed TEXT NOT NULL,       -- UTC, ISO 8601
  change TEXT NOT NULL,        -- e.g. 'realisations 2 -> 4; notes edited'
  previous_spec TEXT NOT NULL, -- the normalised study it replaced
  UNIQUE (run_uid, change)
) STRICT;
-- Two-pass standard deviations (mean first, then the squared deviations): the one-pass form
-- sum x^2 - n mean^2 cancels to noise when every replicate agrees. Views are recreated on open.
DROP VIEW IF EXISTS curve_stats;
CREATE VIEW curve_stats AS
  SELECT r.case_index, r.stage, r.x, r.quantity, COUNT(*) AS n, m.mean AS mean,
         CASE WHEN COUNT(*) > 1
              THEN sqrt(SUM((r.value - m.mean) * (r.value - m.mean)) / (COUNT(*) - 1))
         END AS sd
  FROM records r
  JOIN (SELECT case_index, stage, x, quantity, AVG(value) AS mean FROM records
        GROUP BY case_index, stage, x, quantity) m USING (case_index, stage, x, quantity)
  GROUP BY r.case_index, r.stage, r.x, r.quantity;
DROP VIEW IF EXISTS scalar_stats;
CREATE VIEW scalar_stats AS
  SELECT s.case_index, s.name, COUNT(*) AS n, m.mean AS mean,
         CASE WHEN COUNT(*) > 1
              THEN sqrt(SUM((s.value - m.mean) * (s.value - m.mean)) / (COUNT(*) - 1))
         END AS sd
  FROM scalars s
  JOIN (SELECT case_index, name, AVG(value) AS mean FROM scalars GROUP BY case_index, name) m
    USING (case_index, name)
  GROUP BY s.case_index, s.name;
)SQL";

}  // namespace

const char* schema_sql() { return kSchema; }

}  // namespace sdem
