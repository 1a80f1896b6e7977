#pragma once
// A database's results as text rows, for row-for-row comparisons of two runs: the result tables
// (`realisations` without its timing columns, `records`, `scalars`, `histograms`) with every value
// at full precision.
#include "ensemble/store/inspect.hpp"

#include <string>
#include <vector>

namespace sdem::test {

inline std::vector<std::string> table_rows(const std::string& db) {
  auto h = open_results(db);
  std::vector<std::string> out;
  for (const char* q :
       {"SELECT case_index || '|' || replicate || '|' || status || '|' || seed || '|' || steps FROM realisations ORDER "
        "BY 1",
        "SELECT case_index || '|' || replicate || '|' || record_index || '|' || stage || '|' || x || '|' || quantity "
        "|| '|' || printf('%.17g', value) FROM records ORDER BY case_index, replicate, record_index, quantity",
        "SELECT case_index || '|' || replicate || '|' || name || '|' || printf('%.17g', value) FROM scalars "
        "ORDER BY case_index, replicate, name",
        "SELECT case_index || '|' || replicate || '|' || record_index || '|' || bin || '|' || count FROM histograms "
        "ORDER BY case_index, replicate, record_index, bin"}) {
    sql::Statement s(*h, q);
    while (s.step()) out.push_back(s.column_text(0));
  }
  return out;
}

}  // namespace sdem::test
