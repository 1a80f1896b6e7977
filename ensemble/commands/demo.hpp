#pragma once
/// `sdem demo`: one engine run that shows the pipeline end to end until the ensemble runner
/// exists: a loose cloud of spheres in a box of six servo-controlled walls is compressed
/// isotropically to a target stress; a table, a CSV and a plot are written.
#include <cstdint>
#include <string>

namespace sdem {

struct DemoOptions {
  std::string out_dir = "sdem-demo";  ///< where demo.csv and demo.png go
  std::size_t particles = 600;
  double target_stress = 1e5;  ///< [Pa]
  std::uint64_t seed = 2018;
  int threads = 1;
  bool plot = true;
};

/// Returns 0 when the target stress was reached, 1 otherwise.
int run_demo(const DemoOptions& options);

}  // namespace sdem
