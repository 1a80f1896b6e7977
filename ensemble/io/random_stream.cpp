#include "ensemble/io/random_stream.hpp"

#include <Random123/philox.h>

#include <cmath>

namespace sdem {

RandomStream::RandomStream(std::uint64_t study_seed, std::uint32_t case_index, std::uint32_t replicate, StreamId stream,
                           std::uint64_t substream) noexcept
    : substream_(substream) {
  key_[0] = study_seed;
  key_[1] = (static_cast<std::uint64_t>(case_index) << 40) ^ (static_cast<std::uint64_t>(replicate) << 8) ^
            static_cast<std::uint64_t>(stream);
}

std::uint64_t RandomStream::bits() noexcept {
  if (available_ == 0) {
    r123::Philox4x64 gen;
    r123::Philox4x64::ctr_type ctr = {{counter_++, substream_, 0, 0}};
    r123::Philox4x64::key_type key = {{key_[0], key_[1]}};
    const auto out = gen(ctr, key);
    for (int i = 0; i < 4; ++i) buffer_[i] = out.v[i];
    available_ = 4;
  }
  return buffer_[4 - available_--];
}

double RandomStream::uniform() noexcept {
  // 53 random bits, offset by half an ulp: the result lies strictly inside (0, 1).
  return (static_cast<double>(bits() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

double RandomStream::normal() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_normal_;
  }
  const double u1 = uniform(), u2 = uniform();
  const double rho = std::sqrt(-2.0 * std::log(u1));
  const double phi = 2.0 * 3.14159265358979323846 * u2;
  spare_normal_ = rho * std::sin(phi);
  has_spare_ = true;
  return rho * std::cos(phi);
}

}  // namespace sdem
