#pragma once
/// Confidence bands of a recorded quantity along the strain grid, per case and stage: the
/// pointwise Student-t interval of the mean, the prediction band for a new specimen, or a
/// simultaneous band over the stage's whole curve (simultaneous.hpp). docs/STATISTICS.md.
#include "ensemble/stats/completeness.hpp"
#include "ensemble/store/queries.hpp"

#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace sdem {

enum class BandKind { mean, prediction, simultaneous, conformal };
/// "mean", "prediction", "simultaneous" or "conformal"; InputError naming `option` otherwise.
BandKind parse_band_kind(const std::string& text, const std::string& option = "--kind");
const char* to_string(BandKind kind);

struct BandPoint {
  double x = 0.0;  ///< grid point: axial strain since the first loading stage [-]
  std::size_t n = 0;
  double mean = 0.0, sd = 0.0, lower = 0.0, upper = 0.0;  ///< NaN where undefined (n < 2)
  bool clipped = false;  ///< lower or upper clipped to the quantity's range (make_bands)
};

/// The band of one case over one stage's grid.
struct BandBlock {
  int case_index = 0;
  int stage = 0;  ///< index in the study's stages (0 = isotropic)
  std::string
      method;  ///< "pointwise-t", "prediction-t", "euler-t", "bonferroni-t", "split-conformal"; "" when undefined
  double critical_value =
      0.0;  ///< c of mean +- c sd / sqrt(n) (prediction: c sd sqrt(1 + 1/n); conformal: the score R_(k)); NaN for n < 2
  std::size_t training = 0, calibration = 0;  ///< conformal: the curves of each half of the split (conformal.hpp)
  std::vector<BandPoint> points;
  double max_half_width() const;  ///< largest half-width over the points; NaN if any is undefined
  double max_abs_mean() const;    ///< largest |mean| over the points
};

struct BandSet {
  std::string quantity;
  BandKind kind = BandKind::mean;
  double level = 0.95;
  std::map<int, CaseInfo> cases;
  std::vector<BandBlock> blocks;  ///< by case, then stage
  DatabaseScope scope;            ///< a shard's own database, a merge missing a shard
};

/// Throws InputError unless `quantity` is a recorded quantity (records table).
void check_record_quantity(const std::string& quantity);
/// Throws InputError unless level is in (0, 1).
void check_level(double level, const std::string& option = "--level");

/// The band of one curve block.
BandBlock band_of(const CurveBlock& curve, BandKind kind, double level);

/// Bands of every case's curves (and stage; only `stage` when given); `cases` as the database has them.
/// A quantity bounded by definition (its descriptor's range) has its bands clipped to the range.
BandSet make_bands(const std::string& quantity, double level, BandKind kind, std::map<int, CaseInfo> cases,
                   const std::vector<CurveBlock>& curves, std::optional<int> stage = std::nullopt);
/// CSV `case,stage,x,n,mean,sd,lower,upper,clipped` (empty fields where undefined; clipped 0 or
/// 1) or JSON {"quantity", "kind", "level", "cases": [{"case", "stage", "parameters", "done",
/// "failed", "method", "critical_value", "points": [{"x", "n", "mean", "sd", "lower", "upper",
/// "clipped"}]}]} (null where undefined). Warnings (failed realisations, n = 1) go to `warnings`.
void write_bands(const BandSet& bands, const std::string& format, std::ostream& out, std::ostream& warnings);
/// Warnings of a band set, one line each ("case 1: 2 realisation(s) failed ...").
std::vector<std::string> band_warnings(const BandSet& bands);

}  // namespace sdem
