#include "ensemble/io/vtk.hpp"

#include "engine/core/error.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace sdem {

void write_vtk(const Particles& p, const std::string& path, const std::string& title) {
  const std::string tmp = path + ".part";
  {
    std::ofstream out(tmp);
    if (!out) throw RunFailure(path + ": cannot write the VTK file");
    out.precision(10);
    const std::size_t n = p.size();
    out << "# vtk DataFile Version 3.0\n" << title << "\nASCII\nDATASET POLYDATA\nPOINTS " << n << " double\n";
    for (std::size_t i = 0; i < n; ++i)
      out << p.position[i].x() << ' ' << p.position[i].y() << ' ' << p.position[i].z() << '\n';
    out << "VERTICES " << n << ' ' << 2 * n << '\n';
    for (std::size_t i = 0; i < n; ++i) out << "1 " << i << '\n';
    out << "POINT_DATA " << n << "\nSCALARS id unsigned_int 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < n; ++i) out << p.id[i] << '\n';
    out << "SCALARS radius double 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < n; ++i) out << p.radius[i] << '\n';
    out << "SCALARS roughness double 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < n; ++i) out << p.roughness[i] << '\n';
    out << "VECTORS velocity double\n";
    for (std::size_t i = 0; i < n; ++i)
      out << p.velocity[i].x() << ' ' << p.velocity[i].y() << ' ' << p.velocity[i].z() << '\n';
    out << "VECTORS force double\n";
    for (std::size_t i = 0; i < n; ++i) out << p.force[i].x() << ' ' << p.force[i].y() << ' ' << p.force[i].z() << '\n';
    if (!out.flush()) throw RunFailure(path + ": writing the VTK file failed (disk full?)");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace sdem
