#pragma once
/// Basic numeric types of the engine. All quantities are SI: m, kg, s, N, Pa, rad.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>

namespace sdem {

using Vec3 = Eigen::Vector3d;  ///< a 3-vector (position [m], velocity [m/s], force [N], ...)
using Mat3 = Eigen::Matrix3d;  ///< a 3x3 tensor (stress [Pa], ...)
using Index = std::uint32_t;   ///< particle, contact and wall indices

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace sdem
