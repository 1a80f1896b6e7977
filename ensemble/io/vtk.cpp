#include "ensemble/io/vtk.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

namespace sdem {
namespace {

std::string base64(const void* data, std::size_t n) {
  static const char* const digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* b = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve(4 * ((n + 2) / 3));
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t v = (std::uint32_t{b[i]} << 16) | (i + 1 < n ? std::uint32_t{b[i + 1]} << 8 : 0u) |
                            (i + 2 < n ? std::uint32_t{b[i + 2]} : 0u);
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += i + 1 < n ? digits[(v >> 6) & 63] : '=';
    out += i + 2 < n ? digits[v & 63] : '=';
  }
  return out;
}

// One DataArray of format "binary": the UInt64 byte count and the values, each base64 on its own
// (VTK's reader decodes the header first).
struct DataArray {
  std::string type, name;
  int components = 1;
  std::string text;
};
template <class T>
DataArray data_array(const char* type, const std::string& name, int components, const std::vector<T>& v) {
  const std::uint64_t bytes = v.size() * sizeof(T);
  return {type, name, components, base64(&bytes, sizeof bytes) + base64(v.data(), bytes)};
}

// A PolyData piece: points, and either a vertex per point or lines (two points each).
struct PolyData {
  std::vector<double> points;  // x, y, z of each point
  bool lines = false;
  std::vector<DataArray> point_data, cell_data;
  std::size_t point_count() const { return points.size() / 3; }

  std::string xml(const std::string& title) const {
    const std::size_t n = point_count(), cells = lines ? n / 2 : n;
    std::vector<std::int64_t> connectivity(n), offsets(cells);
    for (std::size_t i = 0; i < n; ++i) connectivity[i] = static_cast<std::int64_t>(i);
    for (std::size_t c = 0; c < cells; ++c) offsets[c] = static_cast<std::int64_t>((c + 1) * (lines ? 2 : 1));
    std::ostringstream x;
    x << "<?xml version=\"1.0\"?>\n<!-- " << title << " -->\n"
      << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      << "<PolyData>\n<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << (lines ? 0 : cells)
      << "\" NumberOfLines=\"" << (lines ? cells : 0) << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
    const auto write = [&](const DataArray& a) {
      x << "<DataArray type=\"" << a.type << "\" Name=\"" << a.name << "\" NumberOfComponents=\"" << a.components
        << "\" format=\"binary\">" << a.text << "</DataArray>\n";
    };
    x << "<PointData>\n";
    for (const DataArray& a : point_data) write(a);
    x << "</PointData>\n<CellData>\n";
    for (const DataArray& a : cell_data) write(a);
    x << "</CellData>\n<Points>\n";
    write(data_array("Float64", "Points", 3, points));
    x << "</Points>\n<" << (lines ? "Lines" : "Verts") << ">\n";
    write(data_array("Int64", "connectivity", 1, connectivity));
    write(data_array("Int64", "offsets", 1, offsets));
    x << "</" << (lines ? "Lines" : "Verts") << ">\n</Piece>\n</PolyData>\n</VTKFile>\n";
    return x.str();
  }
};

void add_point(std::vector<double>& points, const Vec3& p) { points.insert(points.end(), {p.x(), p.y(), p.z()}); }

// The end of the segment from p (inside the periodic cell) towards q, cut where it leaves the cell.
Vec3 wrapped(const Domain& d, Vec3 x) {
  d.wrap(x);
  return x;
}

Vec3 clipped(const Domain& d, const Vec3& p, const Vec3& q) {
  double t = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (!d.periodic[k] || q[k] == p[k]) continue;
    const double lo = d.lo[k], hi = d.lo[k] + d.length[k];
    if (q[k] > hi) t = std::min(t, (hi - p[k]) / (q[k] - p[k]));
    if (q[k] < lo) t = std::min(t, (lo - p[k]) / (q[k] - p[k]));
  }
  return p + std::max(0.0, t) * (q - p);
}

// Per contact: the cell data of its lines.
struct ContactColumns {
  std::vector<std::int64_t> id, first, second;
  std::vector<double> normal_force, tangential_force, overlap, delta_over_sigma;
  std::vector<std::int32_t> law_case;
  std::vector<std::uint8_t> carries, sliding;

  void add(std::int64_t contact, std::int64_t a, std::int64_t b, const Vec3& force, const Vec3& n, double overlap_m,
           double sigma, ContactCase regime, double friction) {
    const double fn = force.dot(n);
    const double ft = (force - fn * n).norm();
    id.push_back(contact);
    first.push_back(a);
    second.push_back(b);
    normal_force.push_back(fn);
    tangential_force.push_back(ft);
    overlap.push_back(overlap_m);
    delta_over_sigma.push_back(sigma > 0.0 ? overlap_m / sigma : std::numeric_limits<double>::quiet_NaN());
    law_case.push_back(static_cast<std::int32_t>(regime));
    carries.push_back(fn > 0.0 ? 1 : 0);
    sliding.push_back(fn > 0.0 && ft >= friction * fn * (1.0 - 1e-9) ? 1 : 0);
  }
  void into(PolyData& poly, const char* second_name) const {
    poly.cell_data = {data_array("Int64", "contact_id", 1, id),
                      data_array("Int64", "first", 1, first),
                      data_array("Int64", second_name, 1, second),
                      data_array("Float64", "normal_force", 1, normal_force),
                      data_array("Float64", "tangential_force", 1, tangential_force),
                      data_array("Float64", "overlap", 1, overlap),
                      data_array("Float64", "delta_over_sigma", 1, delta_over_sigma),
                      data_array("Int32", "law_case", 1, law_case),
                      data_array("UInt8", "carries_force", 1, carries),
                      data_array("UInt8", "sliding", 1, sliding)};
  }
};

PolyData spheres(const State& s) {
  const Particles& p = s.particles;
  PolyData poly;
  std::vector<std::int64_t> id;
  std::vector<double> radius, roughness, velocity, force;
  for (std::size_t i = 0; i < p.size(); ++i) {
    add_point(poly.points, wrapped(s.domain, p.position[i]));
    id.push_back(static_cast<std::int64_t>(p.id[i]));
    radius.push_back(p.radius[i]);
    roughness.push_back(p.roughness[i]);
    add_point(velocity, p.velocity[i]);
    add_point(force, p.force[i]);
  }
  poly.point_data = {data_array("Int64", "id", 1, id), data_array("Float64", "radius", 1, radius),
                     data_array("Float64", "roughness", 1, roughness), data_array("Float64", "velocity", 3, velocity),
                     data_array("Float64", "force", 3, force)};
  return poly;
}

PolyData pair_contacts(const State& s, SnapshotCounts& counts) {
  const Particles& p = s.particles;
  const ContactSet& c = s.pairs;
  PolyData poly;
  poly.lines = true;
  ContactColumns cols;
  std::int64_t contact = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.regime[k] == ContactCase::none) continue;
    const Index a = c.first[k], b = c.second[k];
    const Vec3 pa = wrapped(s.domain, p.position[a]), pb = wrapped(s.domain, p.position[b]);
    const Vec3 l = s.domain.minimum_image(pa - pb);  // from b to a
    const ContactConstants cc = pair_constants(s, a, b);
    const Vec3 n = l.normalized();
    const double friction = s.material_pairs[cc.properties].friction;
    const bool across = (pa - pb - l).norm() > 1e-9 * (p.radius[a] + p.radius[b]);
    const int segments = across ? 2 : 1;
    if (!across) {
      add_point(poly.points, pa);
      add_point(poly.points, pb);
    } else {
      add_point(poly.points, pa);
      add_point(poly.points, clipped(s.domain, pa, pa - l));
      add_point(poly.points, pb);
      add_point(poly.points, clipped(s.domain, pb, pb + l));
    }
    for (int g = 0; g < segments; ++g)
      cols.add(contact, static_cast<std::int64_t>(p.id[a]), static_cast<std::int64_t>(p.id[b]), c.force[k], n,
               c.overlap[k], cc.roughness, c.regime[k], friction);
    ++counts.by_case[static_cast<int>(c.regime[k]) - 1];
    counts.segments += static_cast<std::size_t>(segments);
    ++contact;
  }
  counts.contacts = static_cast<std::size_t>(contact);
  cols.into(poly, "second");
  return poly;
}

PolyData wall_contacts(const State& s, SnapshotCounts& counts) {
  const Particles& p = s.particles;
  const ContactSet& c = s.wall_pairs;
  PolyData poly;
  poly.lines = true;
  ContactColumns cols;
  std::int64_t contact = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.regime[k] == ContactCase::none) continue;
    const Index q = c.first[k], w = c.second[k];
    const Vec3 n = wall_normal(s, k);  // from the wall into the sphere
    const Vec3 centre = wrapped(s.domain, p.position[q]);
    add_point(poly.points, centre);
    add_point(poly.points, centre - (p.radius[q] - c.overlap[k]) * n);
    const ContactConstants cc = wall_constants(s, q, w);
    cols.add(contact++, static_cast<std::int64_t>(p.id[q]), static_cast<std::int64_t>(w), c.force[k], n, c.overlap[k],
             cc.roughness, c.regime[k], s.material_pairs[cc.properties].friction);
  }
  counts.wall_contacts = static_cast<std::size_t>(contact);
  cols.into(poly, "wall");
  return poly;
}

PolyData cell(const State& s) {
  const SampleBox box = sample_box(s);
  PolyData poly;
  poly.lines = true;
  const auto corner = [&](int i) {
    return Vec3(box.lo.x() + ((i & 1) ? box.length.x() : 0.0), box.lo.y() + ((i & 2) ? box.length.y() : 0.0),
                box.lo.z() + ((i & 4) ? box.length.z() : 0.0));
  };
  std::vector<std::int32_t> axis;
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 3; ++k)
      if (!(i & (1 << k))) {  // the edge from corner i along axis k
        add_point(poly.points, corner(i));
        add_point(poly.points, corner(i | (1 << k)));
        axis.push_back(k);
      }
  std::vector<std::uint8_t> periodic;
  for (const std::int32_t k : axis) periodic.push_back(s.domain.periodic[static_cast<std::size_t>(k)] ? 1 : 0);
  poly.cell_data = {data_array("Int32", "axis", 1, axis), data_array("UInt8", "periodic", 1, periodic)};
  return poly;
}

}  // namespace

SnapshotCounts write_snapshot(const State& s, const std::string& stem, const std::string& title) {
  SnapshotCounts counts;
  counts.spheres = s.particles.size();
  const PolyData parts[4] = {spheres(s), pair_contacts(s, counts), wall_contacts(s, counts), cell(s)};
  const char* names[4] = {"spheres", "contacts", "walls", "cell"};
  for (int i = 0; i < 4; ++i) {
    const std::string path = stem + "_" + names[i] + ".vtp";
    try {
      write_file_whole(path, parts[i].xml(title + ", " + names[i]));
    } catch (const std::exception& e) {
      throw RunFailure(path + ": cannot write the VTK file: " + e.what());
    }
  }
  return counts;
}

void write_collection(const std::string& pvd, const std::vector<SnapshotEntry>& entries) {
  std::vector<SnapshotEntry> sorted = entries;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const SnapshotEntry& a, const SnapshotEntry& b) { return a.strain < b.strain; });
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
       "<Collection>\n";
  const char* names[4] = {"spheres", "contacts", "walls", "cell"};
  for (const SnapshotEntry& e : sorted)
    for (int i = 0; i < 4; ++i)
      x << "<DataSet timestep=\"" << format_text("%.10g", e.strain) << "\" part=\"" << i << "\" name=\"" << names[i]
        << "\" file=\"" << e.stem << "_" << names[i] << ".vtp\"/>\n";
  x << "</Collection>\n</VTKFile>\n";
  try {
    write_file_whole(pvd, x.str());
  } catch (const std::exception& e) {
    throw RunFailure(pvd + ": cannot write the VTK collection: " + e.what());
  }
}

std::vector<SnapshotEntry> snapshots_in(const std::string& directory, const std::string& prefix) {
  std::vector<SnapshotEntry> out;
  std::error_code ec;
  const std::string suffix = "_spheres.vtp";
  for (const auto& e : std::filesystem::directory_iterator(directory, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() || name.rfind(prefix, 0) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string stem = name.substr(0, name.size() - suffix.size());
    const auto underscore = stem.rfind('_');
    char* end = nullptr;
    const double strain = std::strtod(stem.c_str() + underscore + 1, &end);
    if (underscore == std::string::npos || *end != '\0') continue;
    out.push_back({strain, stem});
  }
  std::sort(out.begin(), out.end(), [](const SnapshotEntry& a, const SnapshotEntry& b) {
    return a.strain < b.strain || (a.strain == b.strain && a.stem < b.stem);
  });
  return out;
}

}  // namespace sdem
