#pragma once
/// `sdem trend`: a scalar, or a recorded quantity at one grid point, against one swept or
/// designed parameter of a results database (ensemble/stats/trend.hpp computes it).
#include "ensemble/stats/trend.hpp"

#include <optional>
#include <ostream>
#include <string>

namespace sdem {

struct TrendOptions {
  std::string db, quantity, over;
  std::string at;     ///< "STAGE:X" for a recorded quantity (an exact grid point); empty for a scalar
  int baseline = -1;  ///< a case index; -1: each group's lowest value of `over`
  double level = 0.95;
  std::optional<int> fit_degree;  ///< unset: 2 for a study with a design, else 0 (no fit)
  bool log_x = false;
  std::string format = "csv";
};

/// The trend; InputError naming the option for a quantity, pointer, grid point or case the
/// database does not have.
Trend compute_trend(const TrendOptions& o);
/// CSV or JSON of it.
void write_trend(const TrendOptions& o, std::ostream& out);

}  // namespace sdem
