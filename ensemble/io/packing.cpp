#include "ensemble/io/packing.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

namespace sdem {

Packing read_packing(std::istream& in, const std::string& name) {
  Packing pk;
  std::string line;
  std::size_t line_no = 0;
  int columns = 0;
  std::unordered_set<Index> seen;
  auto fail = [&](const std::string& what) { throw InputError(name + ":" + std::to_string(line_no) + ": " + what); };
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    if (line[first] == '#') {
      const auto at = line.find(" box ");
      if (at != std::string::npos && !pk.has_box) {
        std::istringstream s(line.substr(at + 5));
        for (double& v : pk.box) {
          if (!(s >> v)) fail("'box' must be followed by six numbers x0 x1 y0 y1 z0 z1 (m)");
        }
        for (int q = 0; q < 3; ++q) {
          if (!(pk.box[2 * q + 1] > pk.box[2 * q]))
            fail(std::string("box: upper bound of ") + "xyz"[q] + " must exceed the lower bound");
        }
        pk.has_box = true;
      }
      continue;
    }
    std::istringstream s(line);
    std::vector<double> v;
    std::string token;
    while (s >> token) {
      try {
        std::size_t used = 0;
        const double x = std::stod(token, &used);
        if (used != token.size()) throw std::invalid_argument(token);
        v.push_back(x);
      } catch (const std::exception&) {
        fail("'" + token + "' is not a number; expected `id x y z radius [vx vy vz]`");
      }
    }
    if (v.size() != 5 && v.size() != 8)
      fail("expected 5 columns (id x y z radius) or 8 (id x y z radius vx vy vz), got " + std::to_string(v.size()));
    if (columns == 0) columns = static_cast<int>(v.size());
    if (static_cast<int>(v.size()) != columns)
      fail("has " + std::to_string(v.size()) + " columns but earlier lines have " + std::to_string(columns));
    for (double x : v) {
      if (!std::isfinite(x)) fail("non-finite value");
    }
    if (v[0] < 0 || v[0] != std::floor(v[0]) || v[0] > 4e9) fail("id must be a non-negative integer");
    const Index id = static_cast<Index>(v[0]);
    if (!seen.insert(id).second) fail("duplicate id " + std::to_string(id));
    if (!(v[4] > 0.0)) {
      std::ostringstream r;
      r << v[4];
      fail("radius must be > 0 m (got " + r.str() + ")");
    }
    pk.id.push_back(id);
    pk.position.emplace_back(v[1], v[2], v[3]);
    pk.radius.push_back(v[4]);
    pk.velocity.push_back(columns == 8 ? Vec3(v[5], v[6], v[7]) : Vec3::Zero());
  }
  pk.has_velocity = columns == 8;
  if (pk.radius.empty()) throw InputError(name + ": no particles found");
  return pk;
}

Packing read_packing_file(const std::string& path) {
  std::istringstream in(read_file_bounded(path, kMaxPackingBytes, "a packing file"));
  return read_packing(in, path);
}

std::string format_packing(const Packing& packing, const std::string& comment) {
  if (comment.find('\n') != std::string::npos) throw std::logic_error("format_packing: a one-line comment");
  std::string out = "# " + comment + "\n";
  char line[512];
  const auto& b = packing.box;
  std::snprintf(line, sizeof line, "# box %.17g %.17g %.17g %.17g %.17g %.17g (m)\n", b[0], b[1], b[2], b[3], b[4],
                b[5]);
  out += line;
  out += "# columns: id x y z radius vx vy vz (SI units, m and m/s)\n";
  for (std::size_t i = 0; i < packing.id.size(); ++i) {
    const Vec3 &x = packing.position[i], &v = packing.velocity[i];
    std::snprintf(line, sizeof line, "%u %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                  static_cast<unsigned>(packing.id[i]), x.x(), x.y(), x.z(), packing.radius[i], v.x(), v.y(), v.z());
    out += line;
  }
  return out;
}

Domain periodic_cell(const Packing& packing) {
  const auto& b = packing.box;
  Domain d;
  d.periodic = {true, true, true};
  d.lo = Vec3(b[0], b[2], b[4]);
  d.length = Vec3(b[1] - b[0], b[3] - b[2], b[5] - b[4]);
  return d;
}

}  // namespace sdem
