#pragma once
/// Every quantity sdem records and every per-realisation scalar, declared once: the stored name,
/// the SI unit, one line of meaning, the range it lives in by definition, and how it is read from
/// a record (or from a realisation's records). The store's names and values, the CSV of
/// `sdem run --case`, the checks of a quantity name (stopping rule, `bands`, `compare`, `plan`,
/// `report`), the report's families and the tables of docs/DATABASE.md follow from these two
/// lists; tests/ensemble/test_quantities.cpp holds the docs to them.
///
/// Adding a quantity: one entry here (and, if it is a new measurement, a field of `LabRecord`).
/// Stored names are stable: a database written before reads with the same names.
#include "engine/loading/laboratory.hpp"

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sdem {

/// Where a quantity's values lie by definition (the bounds of an interval of its mean).
enum class Range {
  real,           ///< any real number
  non_negative,   ///< [0, inf)
  unit_interval,  ///< [0, 1]: shares, fractions, porosity
};
std::string_view range_name(Range r) noexcept;

/// What the per-realisation scalars are read from: a realisation's records, in order, and its
/// stage summaries (plain engine data).
struct LabOutcome {
  std::vector<LabRecord> records;
  std::vector<StageSummary> stages;
  double peak_overlap = 0.0;  ///< largest overlap / smaller radius, every step [-]
};

/// A quantity of every record (the `records` table, long format).
struct RecordQuantity {
  std::string name;     ///< stored name (`records.quantity`)
  std::string unit;     ///< SI unit; "-" for a dimensionless one
  std::string meaning;  ///< one line (docs/DATABASE.md)
  std::string family;   ///< the report's group of band plots
  Range range = Range::real;
  /// Its value in a record; NaN where the record's stage does not measure it (not stored).
  std::function<double(const LabRecord&)> read;
};

/// A number per realisation (the `scalars` table).
struct ScalarQuantity {
  std::string name;
  std::string unit;
  std::string meaning;
  Range range = Range::real;
  /// Its value; empty where the realisation has none (a modulus exponent without a stiffness stage).
  std::function<std::optional<double>(const LabOutcome&)> read;
};

/// In the order they are stored, listed and plotted.
const std::vector<RecordQuantity>& record_quantities();
const std::vector<ScalarQuantity>& scalar_quantities();

/// nullptr when `name` is not one.
const RecordQuantity* find_record_quantity(std::string_view name) noexcept;
const ScalarQuantity* find_scalar_quantity(std::string_view name) noexcept;

/// "a, b, c": every record quantity's name (for messages that list what is allowed).
std::string record_quantity_list();
/// Every scalar's name, then every record quantity's.
std::string quantity_list();

/// The scalars a realisation has, in scalar_quantities() order.
std::vector<std::pair<std::string, double>> realisation_scalars(const LabOutcome& outcome);

/// The records as CSV: `stage,stage_index,x`, every record quantity by its stored name, then
/// `step,time`; a quantity the record's stage does not measure is empty.
std::string records_csv(const std::vector<LabRecord>& records);

/// The two tables of docs/DATABASE.md ("Quantities in `records`", "Scalars") as Markdown.
std::string quantity_tables_markdown();

}  // namespace sdem
