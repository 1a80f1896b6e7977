#pragma once
/// `sdem summary`: per case, realisations done / failed (with a warning that failures can bias
/// the intervals), the stopping rule's outcome when the study has one, and for each
/// per-realisation scalar the mean, standard deviation and confidence interval of the mean
/// (Student t; undefined for one realisation).
#include <ostream>
#include <string>

namespace sdem {

/// format: "table", "csv" or "json".
void write_summary(const std::string& db_path, const std::string& format, std::ostream& out, std::ostream& warnings,
                   double level = 0.95);

}  // namespace sdem
