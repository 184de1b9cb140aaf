// The observer's health (docs/OBSERVER.md "Health, flags and events" and
// "Pieces"): owns the row flags, the model checks with their timers (output
// error and residual averages, the lock-up timer, the time side friction has
// adapted) and the event log (each flag's first appearance, with its time).
// The flag codes are the C ABI's DRILLCPP_FLAG_*. The input checks are the
// input conditioning's (cpp/obs_input.hpp); this piece judges the model.
// Its settings are fixed at construction; serialize() lists its run state.
#pragma once
#include <array>
#include <cstdint>

namespace drillcpp {

enum class Health { Ok = 0, Degraded = 1, Lost = 2 };
// Row flags and event codes (the C ABI's DRILLCPP_FLAG_*).
enum Flag : unsigned {
  kFlagSpeedScale = 1, kFlagTorqueScale = 2, kFlagTorqueSign = 4, kFlagRopScale = 8, kFlagDeadSpeed = 16,
  kFlagNoOnBottom = 32, kFlagAtBound = 64, kFlagLockup = 128, kFlagOutputError = 256, kFlagWarmStart = 512,
  kFlagGap = 1024, kFlagSpike = 2048, kFlagMuUntuned = 4096, kFlagResidual = 8192,
  kFlagMuSUnseen = 16384, kFlagWobScale = 32768
};
// Flags that make a row's estimates untrustworthy (health degraded).
constexpr unsigned kFlagsDegrading = kFlagSpeedScale | kFlagTorqueScale | kFlagTorqueSign | kFlagRopScale |
                                     kFlagDeadSpeed | kFlagNoOnBottom | kFlagAtBound | kFlagOutputError |
                                     kFlagSpike | kFlagMuUntuned | kFlagResidual | kFlagWobScale;
constexpr unsigned kFlagLast = kFlagWobScale;
const char* flag_description(int code);

// Side friction is observable only with contact: int r_o F_N dx below this
// (N m per unit mu, e.g. a vertical well without a normal force) freezes mu
// and leaves the torque unjudged.
constexpr double kMinContact = 100.0;
constexpr double kCheckHold = 2.0;  // s a torque condition must persist before it is flagged

struct Event {
  double time;
  int code;  // one Flag
};

class HealthMonitor {
 public:
  static constexpr int kLogSize = 256;  // most recent events kept
  struct Settings {
    double omega_on = 0;       // rotating above this, rad/s
    double lockup_time_s = 0;
    double adapt_time_mu_s = 0;
  };
  // What the model checks of one valid sample read.
  struct Sample {
    double e, w, w_avg, w_dev, dtm;      // output error; measured speed, its 5 s mean and deviation; interval
    double bit_omega, wc_bit, omega_c;   // the model bit's speed and threshold, the string's stick threshold
    double mu_s, mu_k, a1, a2;           // the estimates
    bool rotating, on_bottom, on_bottom_phase, axial_info, recovering;
    bool mu_frozen, mu_excited, mu_s_seen;
  };
  HealthMonitor() = default;
  explicit HealthMonitor(const Settings& s) : s_(s) {}
  void reset();
  // The model checks of one valid sample; returns their flags.
  unsigned check(const Sample& x);
  // A warm start: the averages and timers of the model checks restart.
  void restart();
  // The flags of this row: logs the first appearance of each as an event.
  inline void set_flags(unsigned flags, double t);
  std::int64_t event_count() const { return event_count_; }
  const Event& event(std::int64_t i) const { return events_[static_cast<std::size_t>(i % kLogSize)]; }

  template <class A>
  void serialize(A& a) {
    constexpr std::int64_t kBig = std::int64_t(1) << 62;  // beyond any count a run reaches
    a.io(flags_);
    for (Event& e : events_) a.io(e.time), a.io(e.code);
    a.io_in(event_count_, std::int64_t(0), kBig, "event_count_");
    a.io(stuck_s_), a.io(e_avg_), a.io(err_s_), a.io(e_lp_), a.io(e_ms_), a.io(resid_s_), a.io(mu_tuned_s_);
  }

 private:
  Settings s_;
  unsigned flags_ = 0;  // the last row's
  std::array<Event, kLogSize> events_{};
  std::int64_t event_count_ = 0;
  double stuck_s_ = 0, e_avg_ = 0, err_s_ = 0, e_lp_ = 0, e_ms_ = 0, resid_s_ = 0, mu_tuned_s_ = 0;
};

inline void HealthMonitor::set_flags(unsigned flags, double t) {
  for (unsigned bit = 1; bit <= kFlagLast; bit <<= 1)
    if ((flags & bit) && !(flags_ & bit)) {
      events_[static_cast<std::size_t>(event_count_ % kLogSize)] = {t, static_cast<int>(bit)};
      ++event_count_;
    }
  flags_ = flags;
}

}  // namespace drillcpp
