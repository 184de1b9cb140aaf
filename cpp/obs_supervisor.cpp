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

bool Supervisor::observe(const double* m, double rop, double dtm, double t) {
  if (std::isfinite(m[kMeasRop]) || std::isfinite(m[kMeasOnBottom]) || std::isfinite(m[kMeasBitDepth])) axial_info_ = true;
  // Axial state: explicit flag, else measured depths, else our own tracking.
  axial_.advance(rop, dtm);
  bool on_bottom = axial_.on_bottom;
  if (std::isfinite(m[kMeasOnBottom])) on_bottom = m[kMeasOnBottom] > 0.5;
  else if (std::isfinite(m[kMeasBitDepth]) && std::isfinite(m[kMeasHoleDepth]))
    on_bottom = m[kMeasBitDepth] >= m[kMeasHoleDepth] - 1e-3;
  if (on_bottom && !on_bottom_phase()) on_bottom_since_ = t;
  return on_bottom;
}

void Supervisor::decide(bool rotating, bool moving, bool on_bottom, double t) {
  const Phase p = !rotating ? Phase::Idle
                  : on_bottom ? (t - on_bottom_since_ >= s_.settle_s && moving ? Phase::OnBottomTuning
                                                                               : Phase::OnBottomSettling)
                  : moving ? Phase::AxialMotion
                           : Phase::OffBottomTuning;
  if (p == phase_ && log_count_ > 0) return;
  phase_ = p;
  log_[static_cast<std::size_t>(log_count_ % kLogSize)] = {t, p};
  ++log_count_;
}

// A member added to Supervisor must be listed in serialize() (or, if it is a
// setting, in Settings); then update this size (tests/cpp/test_checkpoint.cpp
// checks that a restored copy continues bit for bit).
static_assert(sizeof(Supervisor) == sizeof(Supervisor::Settings) + 48 + 16 * Supervisor::kLogSize + 8,
              "Supervisor changed: list the new member in serialize(), then update this size");

}  // namespace drillcpp
