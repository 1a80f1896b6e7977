#pragma once
/// The schema of a results database (docs/DATABASE.md): STRICT tables, two views, and its
/// version in PRAGMA user_version.

namespace sdem {

/// 2: records.stage is the stage's index in the study (0 = isotropic), x the cumulative axial
/// strain since the first loading stage. 1 (sdem 0.1 before the stage key): stage names.
inline constexpr int kSchemaVersion = 2;

/// The tables (CREATE ... IF NOT EXISTS) and the views (dropped and created again), run each time
/// a database is opened to be written. New tables are added here without a version change, as
/// `runs` was.
const char* schema_sql();

}  // namespace sdem
