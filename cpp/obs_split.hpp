// The a1/a2 split from operating points, inside the observer (docs/OBSERVER.md
// "The split from operating points"). The gradient law separates a1 from a2
// by the slope of torque on v/omega within a torsional cycle; a depth-of-cut
// bit (the paper's own truth, MODEL.md §12) does not follow that slope, but
// it does follow the rate law across the levels of ROP and RPM a driller
// holds. This piece measures the torque on bit from the top, sample by
// sample,
//     tau_bit = sgn tau0 - (mu_k C(WOB) + drag |omega|),
// (tau0 the conditioned measured torque, mu_k the observer's off-bottom
// estimate, C(WOB) the string's contact torque per unit mu at the sample's
// WOB, tabulated at construction, drag the viscous drag per rad/s), and feeds
// it to an OperatingPoints fit (cpp/operating_points.hpp: steady windows,
// levels, intervals, the wear-flat regime left out). When a fit holds, the
// observer pins a1 to it and its gradient law adapts only the observable
// level a2 + a1 v/omega (cpp/obs_laws.hpp AdaptiveLaws::pin_a1).
// Owns: its settings (immutable: the fit's settings, the contact table, the
// drag) apart from its run state, the OperatingPoints accumulator, which
// serialize() lists; the latest fit is recomputed from it (it is a function
// of the points). sample() allocates nothing.
#pragma once
#include <cmath>
#include <vector>

#include "operating_points.hpp"

namespace drillcpp {

class SplitFromFit {
 public:
  struct Settings {
    bool enabled = false;         // observer.split = fit
    OperatingPointParams fit;     // windows, levels, depth span, bit radius
    std::vector<double> contact;  // C at WOB = j * wob_step, N m per unit mu (j = 0 .. size - 1)
    double wob_step = 1.0;        // N
    double drag = 0.0;            // viscous drag of the whole string, N m per rad/s
  };
  SplitFromFit() = default;
  explicit SplitFromFit(Settings s) : s_(std::move(s)), points_(s_.fit) { reset(); }
  void reset() {
    points_.reset();
    fit_ = points_.fit();
  }
  bool enabled() const { return s_.enabled; }
  const Settings& settings() const { return s_; }
  // The string's off-bottom torque at a WOB (N; NaN: 0), kinetic mu and speed.
  double string_torque(double wob, double mu_k, double omega) const {
    const double x = std::isfinite(wob) && wob > 0 ? wob / s_.wob_step : 0.0;
    const std::size_t last = s_.contact.size() - 1;
    const std::size_t j = std::min(static_cast<std::size_t>(x), last > 0 ? last - 1 : 0);
    const double f = last > 0 ? std::min(x - static_cast<double>(j), 1.0) : 0.0;
    const double c = s_.contact[j] + f * (s_.contact[std::min(j + 1, last)] - s_.contact[j]);
    return mu_k * c + s_.drag * std::abs(omega);
  }
  // One sample (valid: finite speed and torque). `drilling`: on bottom and
  // rotating. Returns true when it closed a window into a new point; fit()
  // is then the new fit.
  bool sample(double t, double rop, double omega, double tau0, bool valid, bool drilling, double depth, double wob,
              double mu_k) {
    const double sgn = omega >= 0 ? 1.0 : -1.0;
    const double tau_bit = valid ? sgn * tau0 - string_torque(wob, mu_k, omega) : NAN;
    const bool on = valid && drilling && std::isfinite(tau_bit);
    const std::int64_t stick_slip = points_.stick_slip_windows();
    const bool point = points_.update(t, rop, std::abs(omega), on ? tau_bit : 0.0, on, depth, wob);
    if (point || points_.stick_slip_windows() != stick_slip) fit_ = points_.fit();  // a window closed
    return point;
  }
  const OperatingFit& fit() const { return fit_; }
  int points() const { return points_.point_count(); }
  const OperatingPoints& accumulator() const { return points_; }  // its windows and formations

  template <class A>
  void serialize(A& a) {
    points_.serialize(a);
    if (a.reading()) fit_ = points_.fit();
  }

 private:
  Settings s_;
  OperatingPoints points_;
  OperatingFit fit_;
};

// A member added to SplitFromFit must be listed in serialize() (or be a
// setting); then update this (tests/cpp/test_checkpoint.cpp restores the
// piece alone and checks the run continues bit for bit).
static_assert(sizeof(SplitFromFit) ==
                  sizeof(SplitFromFit::Settings) + sizeof(OperatingPoints) + sizeof(OperatingFit),
              "SplitFromFit changed: list the new member in serialize(), then update this");

}  // namespace drillcpp
