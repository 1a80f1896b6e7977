#pragma once
/// Confidence bands of a recorded quantity along the axial-strain grid, per case: the pointwise
/// Student-t interval of the mean, the prediction band for a new specimen, or a simultaneous
/// band over the whole curve (max-t bootstrap over replicates, seeded).
#include <ostream>
#include <string>
#include <vector>

namespace sdem {

enum class BandKind { mean, prediction, simultaneous };

struct BandPoint {
  int case_index = 0;
  double x = 0.0;  ///< axial strain (grid) [-]
  std::size_t n = 0;
  double mean = 0.0, sd = 0.0, lower = 0.0, upper = 0.0;
};

/// Unit of a stored quantity ("Pa", "-", "J", "N").
std::string quantity_unit(const std::string& quantity);

std::vector<BandPoint> compute_bands(const std::string& db_path, const std::string& quantity, double level,
                                     BandKind kind, int bootstrap = 2000, std::uint64_t seed = 1);
void write_bands(const std::vector<BandPoint>& bands, const std::string& format, std::ostream& out);
/// Case labels "{json parameters}" by case index.
std::vector<std::string> case_labels(const std::string& db_path);

}  // namespace sdem
