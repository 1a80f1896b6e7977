// VTK snapshots: the file ParaView reads has one point per sphere and every field.
#include "ensemble/io/vtk.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace sdem;

TEST_CASE("VTK snapshot holds every sphere and field", "[io][vtk]") {
  Particles p;
  p.add(7, Vec3(0.1, 0.2, 0.3), 0.01, 2650.0, 0, 5e-5);
  p.add(9, Vec3(0.4, 0.5, 0.6), 0.02, 2650.0, 0, 1e-4);
  p.velocity[1] = Vec3(1.0, -2.0, 3.0);
  const auto path =
      std::filesystem::temp_directory_path() / ("sdem_test_snapshot_" + std::to_string(::getpid()) + ".vtk");
  write_vtk(p, path.string());
  CHECK_FALSE(std::filesystem::exists(path.string() + ".part"));
  std::ifstream in(path);
  std::stringstream all;
  all << in.rdbuf();
  const std::string s = all.str();
  CHECK_THAT(s, Catch::StartsWith("# vtk DataFile Version 3.0"));
  CHECK_THAT(s, Catch::Contains("POINTS 2 double\n0.1 0.2 0.3\n0.4 0.5 0.6\n"));
  CHECK_THAT(s, Catch::Contains("SCALARS id unsigned_int 1\nLOOKUP_TABLE default\n7\n9\n"));
  CHECK_THAT(s, Catch::Contains("SCALARS radius double 1\nLOOKUP_TABLE default\n0.01\n0.02\n"));
  CHECK_THAT(s, Catch::Contains("SCALARS roughness double 1\nLOOKUP_TABLE default\n5e-05\n0.0001\n"));
  CHECK_THAT(s, Catch::Contains("VECTORS velocity double\n0 0 0\n1 -2 3\n"));
  CHECK_THAT(s, Catch::Contains("VECTORS force double\n"));
  std::filesystem::remove(path);
}
