#pragma once
/// The three axes of a laboratory cell, each driven by its pair of walls or by the periodic cell
/// length, through one set of verbs: drive at a strain rate, servo to a stress, hold. Every
/// stage is written in these verbs, so that it runs in every cell (walls, periodic-lateral,
/// periodic).
#include "engine/core/types.hpp"
#include "engine/simulation.hpp"

#include <array>

namespace sdem {

class CellAxes {
 public:
  CellAxes() = default;
  /// `lower`, `upper`: the wall indices of each axis, -1 on a periodic axis.
  CellAxes(Simulation& sim, const std::array<int, 3>& lower, const std::array<int, 3>& upper)
      : sim_(&sim), lo_(lower), hi_(upper) {}

  bool walled(int q) const noexcept { return lo_[q] >= 0; }
  /// The length of axis q: between its walls, or the periodic length [m].
  double length(int q) const;
  /// |dL/dt| / L of axis q now [1/s].
  double rate(int q) const;
  /// Mean normal stress on axis q: its walls, or Love-Weber sigma_qq on a periodic axis [Pa].
  double stress(int q) const;

  /// Moves axis q at `strain_rate` (compression +) [1/s]: the true rate (d ln L / dt = -rate), or
  /// the nominal one (dL/dt = -rate x `reference_length` [m]).
  void drive(int q, double strain_rate, bool true_rate, double reference_length);
  /// Stress control of axis q towards `target` [Pa], |dL/dt| / L at most `max_rate` [1/s].
  void servo(int q, double target, double max_rate, double relaxation);
  /// Holds axis q still.
  void hold(int q);

 private:
  Simulation* sim_ = nullptr;
  std::array<int, 3> lo_{-1, -1, -1}, hi_{-1, -1, -1};
};

}  // namespace sdem
