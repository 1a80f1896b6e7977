#pragma once
/// Particle snapshots for ParaView: legacy VTK polydata (ASCII), one point per sphere with the
/// fields id, radius, roughness, velocity and force. Written atomically (temporary file, then
/// rename): a crash never leaves half a file.
#include "engine/particles/particles.hpp"

#include <string>

namespace sdem {

void write_vtk(const Particles& particles, const std::string& path, const std::string& title = "sdem");

}  // namespace sdem
