#pragma once
/// The particle store: structure of arrays, one slot per sphere.
#include "engine/core/types.hpp"

#include <cstddef>
#include <vector>

namespace sdem {

/// Spheres as structure-of-arrays. Velocities are the fluctuation about the homogeneous
/// deformation of a periodic cell (docs/PHYSICS.md, "Periodic cell"); with a fixed cell they are
/// plain velocities. Forces and torques are the net values of the last force evaluation, before
/// local damping.
struct Particles {
  std::vector<Vec3> position;          ///< x [m]
  std::vector<Vec3> velocity;          ///< v [m/s]
  std::vector<Vec3> angular_velocity;  ///< omega [rad/s]
  std::vector<Vec3> force;             ///< F [N]
  std::vector<Vec3> torque;            ///< T [N m]
  std::vector<double> radius;          ///< r [m]
  std::vector<double> mass;            ///< m [kg]
  std::vector<double> inertia;         ///< I = 2/5 m r^2 [kg m^2]
  std::vector<double> roughness;       ///< sigma_i, RMS summit height [m] (0 = smooth)
  std::vector<Index> material;         ///< index into the simulation's materials
  std::vector<Index> id;               ///< user-facing identifier (stable across reordering)

  /// Every per-sphere column, declared once: f(column) for each.
  template <class F>
  void for_each_field(F&& f) {
    f(position);
    f(velocity);
    f(angular_velocity);
    f(force);
    f(torque);
    f(radius);
    f(mass);
    f(inertia);
    f(roughness);
    f(material);
    f(id);
  }

  std::size_t size() const noexcept { return radius.size(); }
  /// Renumbers the spheres: new sphere i is old sphere order[i].
  void permute(const std::vector<Index>& order);

  /// Appends a sphere at rest. Mass and inertia follow from `density` [kg/m^3].
  void add(Index user_id, const Vec3& x, double r, double density, Index material_index = 0, double roughness = 0.0);
  void reserve(std::size_t n);
};

}  // namespace sdem
