#include "obs_supervisor.hpp"

#include <cmath>

#include "obs_input.hpp"

namespace drillcpp {

void Supervisor::reset() {
  phase_ = Phase::Idle;
  on_bottom_since_ = 0;
  axial_ = Axial::at(s_.bit_depth, s_.hole_depth);
  axial_info_ = was_on_bottom_ = false;
  log_count_ = 0;
}

// A member added to Supervisor must be listed in serialize() (or, if it is a
// setting, in Settings); then update this size (tests/cpp/test_checkpoint.cpp
// checks that a restored copy continues bit for bit).
static_assert(sizeof(Supervisor) == sizeof(Supervisor::Settings) + 48 + 16 * Supervisor::kLogSize + 8,
              "Supervisor changed: list the new member in serialize(), then update this size");

}  // namespace drillcpp
