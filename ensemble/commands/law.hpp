#pragma once
/// `sdem law`: the rough-gw normal law as CSV (overlap,force,stiffness,case), for plotting and
/// for checking it against anything else.
#include <ostream>
#include <string>

namespace sdem {

struct LawCurveOptions {
  double mu = 10.0;      ///< [-]
  double sigma = 0.0;    ///< pair roughness [m]
  double radius = 0.0;   ///< effective radius R* [m]
  double modulus = 0.0;  ///< effective modulus E* [Pa]
  std::string coefficients = "table";
  double from = 0.0;  ///< first overlap [m] (negative: a gap); default -3.5 sigma
  double to = 0.0;    ///< last overlap [m]; default 3 sigma
  bool has_from = false, has_to = false;
  int points = 201;
};

/// Writes the CSV; InputError for bad options (naming the option).
void write_law_curve(const LawCurveOptions& options, std::ostream& out);

}  // namespace sdem
