#pragma once
/// Reader for packing files: `# ... box x0 x1 y0 y1 z0 z1 ...` on a comment line, then one sphere
/// per line, `id x y z radius` or `id x y z radius vx vy vz` (SI units). The format of
/// the benchmark packings in bench/data/ (see docs/PERFORMANCE.md).
#include "engine/boundary/domain.hpp"
#include "engine/core/types.hpp"

#include <array>
#include <istream>
#include <string>
#include <vector>

namespace sdem {

struct Packing {
  std::array<double, 6> box{};  ///< x0 x1 y0 y1 z0 z1 [m]
  bool has_box = false;
  bool has_velocity = false;
  std::vector<Index> id;
  std::vector<Vec3> position;  ///< [m]
  std::vector<double> radius;  ///< [m]
  std::vector<Vec3> velocity;  ///< [m/s] (zero when the file has none)
};

/// Parses a packing; `name` is used in error messages (InputError: "name:LINE: what; fix").
Packing read_packing(std::istream& in, const std::string& name);
/// The most a packing file may hold: 1e6 spheres of 8 columns at full precision, with room [bytes].
inline constexpr std::size_t kMaxPackingBytes = std::size_t{512} << 20;
/// A packing file: a regular file of at most kMaxPackingBytes (io/text.hpp, read_file_bounded).
Packing read_packing_file(const std::string& path);

/// The packing as text that read_packing reads back to the same doubles (17 significant digits):
/// `comment` (one line, without '#') first, then the box line, then `id x y z radius vx vy vz`.
std::string format_packing(const Packing& packing, const std::string& comment);

/// The packing's box as a cell periodic in x, y and z (the packing must have a box).
Domain periodic_cell(const Packing& packing);

}  // namespace sdem
