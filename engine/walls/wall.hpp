#pragma once
/// Rigid axis-aligned planar walls, moved at a prescribed velocity or by a stress servo.
#include "engine/core/types.hpp"

#include <vector>

namespace sdem {

enum class WallControl { velocity, stress };

/// A plane x_axis = position whose normal `normal_sign` * e_axis points into the sample.
/// Spheres touch it from the side the normal points to. It acts as a sphere of infinite radius
/// and mass with its own material and roughness.
struct Wall {
  int axis = 2;           ///< 0, 1, 2 for x, y, z
  int normal_sign = +1;   ///< +1: particles lie at x_axis > position; -1: below
  double position = 0.0;  ///< [m]
  double velocity = 0.0;  ///< along +e_axis [m/s]; set by the servo in stress control
  WallControl control = WallControl::velocity;
  double target_stress = 0.0;  ///< normal stress target, compression positive [Pa]
  double max_speed = 1.0;      ///< servo speed limit [m/s]
  double relaxation = 0.5;     ///< servo: fraction of the force error corrected per reference step (servo.hpp) [-]
  Index material = 0;          ///< index into the simulation's materials
  double roughness = 0.0;      ///< sigma of the wall surface [m]
};

/// Six walls enclosing the box [lo, hi] with inward normals, in the order -x, +x, -y, +y, -z, +z
/// (lower then upper wall of each axis); every other field is copied from `prototype`.
std::vector<Wall> box_walls(const Vec3& lo, const Vec3& hi, const Wall& prototype);

}  // namespace sdem
