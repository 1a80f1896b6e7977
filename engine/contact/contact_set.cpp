#include "engine/contact/contact_set.hpp"

#include <algorithm>

namespace sdem {

std::size_t ContactSet::active() const noexcept {
  return static_cast<std::size_t>(std::count_if(regime.begin(), regime.end(),
                                                [](ContactCase c) { return c != ContactCase::none; }));
}

void ContactSet::resize(std::size_t n, bool with_rolling) {
  first.resize(n);
  second.resize(n);
  tangential.resize(n);
  tangential_stiffness.resize(n);
  rolling.resize(with_rolling ? n : 0);
  force.resize(n);
  moment.resize(n);
  rolling_torque.resize(with_rolling ? n : 0);
  overlap.resize(n);
  regime.resize(n);
}

}  // namespace sdem
