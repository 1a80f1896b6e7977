#pragma once
/// Counter-based random streams (Random123 Philox4x64-10), keyed by (study seed, case,
/// replicate, stream). A stream's numbers depend only on its key and position, never on thread
/// count or execution order. Distributions use sdem's own transforms (std:: distributions are
/// not portable across standard libraries).
#include <cstdint>

namespace sdem {

/// Named streams of a realisation (the values are part of the key: never renumber them).
enum class StreamId : std::uint32_t { sizes = 1, positions = 2, roughness = 3, velocities = 4, other = 5, design = 6 };

class RandomStream {
 public:
  /// `substream` (the second word of the counter) tells apart streams of one key: the roughness
  /// draws of one packing (replication). Substream 0 is the stream of the key alone, as before.
  RandomStream(std::uint64_t study_seed, std::uint32_t case_index, std::uint32_t replicate, StreamId stream,
               std::uint64_t substream = 0) noexcept;

  /// 64 random bits.
  std::uint64_t bits() noexcept;
  /// Uniform in (0, 1): never exactly 0 or 1.
  double uniform() noexcept;
  /// Standard normal by the Box-Muller transform (both values of a pair are used).
  double normal() noexcept;

 private:
  std::uint64_t key_[2];
  std::uint64_t counter_ = 0;
  std::uint64_t substream_ = 0;
  std::uint64_t buffer_[4] = {0, 0, 0, 0};
  int available_ = 0;
  double spare_normal_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace sdem
