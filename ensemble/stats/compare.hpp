#pragma once
/// `sdem compare`: paired differences B - A between two cases over the replicates both have
/// (the paired design gives replicate r the same sizes and positions in every case), with the
/// Student-t interval of the mean difference; for a recorded quantity per grid point, for a
/// scalar once.
#include <ostream>
#include <string>

namespace sdem {

void write_comparison(const std::string& db_path, const std::string& quantity, int case_a, int case_b, double level,
                      std::ostream& out);

}  // namespace sdem
