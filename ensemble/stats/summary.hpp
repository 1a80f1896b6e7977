#pragma once
/// `sdem summary`: per case, realisations done / failed, and for each per-realisation scalar the
/// mean, standard deviation and 95 % confidence interval of the mean (Student t).
#include <ostream>
#include <string>

namespace sdem {

/// format: "table", "csv" or "json".
void write_summary(const std::string& db_path, const std::string& format, std::ostream& out, double level = 0.95);

}  // namespace sdem
