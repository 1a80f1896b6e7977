#include "engine/walls/wall.hpp"

namespace sdem {

std::vector<Wall> box_walls(const Vec3& lo, const Vec3& hi, const Wall& prototype) {
  std::vector<Wall> walls;
  walls.reserve(6);
  for (int q = 0; q < 3; ++q) {
    for (int sign : {+1, -1}) {
      Wall w = prototype;
      w.axis = q;
      w.normal_sign = sign;
      w.position = sign > 0 ? lo[q] : hi[q];
      walls.push_back(w);
    }
  }
  return walls;
}

}  // namespace sdem
