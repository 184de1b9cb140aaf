// The bit-rock law from operating points (docs/OPERATING_POINTS.md): the
// rate law tau_b = a2 + a1 V / omega (MODEL.md §8) fitted across the levels
// of block velocity V and speed omega a driller holds, not within a
// torsional cycle. Works on data at any rate from 0.2 Hz to 100 Hz: it needs
// only means over windows of steady drilling.
//
// Each sample (time, V, omega, torque on bit, on bottom, depth, WOB) goes
// into the current window. A window of `window_s` seconds becomes an
// operating point when every sample in it was on bottom and valid, V > 0 and
// omega > 0, and drilling was steady: the means of V and of omega over the
// window's two halves differ by less than `steady_rel` of the window's mean,
// and those of the WOB, where given, by less than `wob_drift_rel`. Halves,
// not a standard deviation: stick-slip makes omega swing by its whole mean
// within a cycle, and that is part of the operating point, while a step or a
// drift of the level is not. Stick-slip itself is left out, though: where
// the bit sticks, the mean torque on bit is not a2 + a1 V / omega-bar (it
// cuts only in the slip phase, at speeds far above the mean), so a window
// whose torque on bit swings by more than `torque_cv_max` of its mean
// (standard deviation over mean; the surface torque of a sticking string
// swings by its bit torque's size) makes no point. The WOB criterion is what
// leaves the wear-flat regime out: while the WOB is below a l sigma the
// wear flats hold the bit, the string compresses, and the WOB climbs (about
// 24 kN per 20 s at 10 m/h on the paper's string), so no window there is
// steady. Any other sample ends the window without a point.
//
// The fit is ordinary least squares of the points' mean torque on their
// V / omega (omega the window mean) over the last `max_points` points within
// `depth_span_m` of the newest: a1 the slope, a2 the intercept, each with a
// 90 % interval from the standard errors and Student's t with n - 2 degrees
// of freedom. Windows of one operating level are not independent samples
// of the law, so the residual variance is taken over levels, not windows
// (docs/OPERATING_POINTS.md "Intervals"). The law is "not identifiable"
// (with the reason) with fewer than `min_levels` levels of V/omega or when
// they span less than `min_span` of their mean.
//
// Formations (docs/OPERATING_POINTS.md "Formation boundaries"): each new
// point is checked against what the current formation's points predict for
// its V/omega (the fit's line when it holds, status Ok, else the mean of the
// points at its level). A point whose torque departs from that by more than
// `change_rel` of it waits; `change_points` departing points in a row, on
// the same side (the later ones by more than half of change_rel), are a new
// formation (with the windows just before them that departed on the same
// side by more than half of change_rel: a change too small to start a run at
// their level): from its first point on, the fit uses
// only the new formation's points, and its top lies between the last
// window that followed the old law and the first that did not (the first
// window's first depth and the one before's last). A departing point waits
// outside the fit until it is confirmed or a point follows the law again
// (then it was an outlier and stays out of every fit); a point at a level
// the formation cannot predict (no line yet, a new level) cannot tell, and
// a waiting run then joins the fit. The fits of earlier formations stay readable
// (formation_fit) while their points are kept.
//
// Owns: its settings (immutable) apart from its run state (the current
// window's sums, the ring of points and their count), which serialize()
// lists (the observer's pieces' convention, docs/OBSERVER.md "Pieces"): no
// allocation after construction; update() and fit() allocate nothing.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "steady_window.hpp"

namespace drillcpp {

struct OperatingPointParams {
  double window_s = 20.0;       // length of a window (s)
  double steady_rel = 0.03;     // max change of V and of omega between a window's halves / their mean
  double wob_drift_rel = 0.03;  // max change of the WOB between a window's halves / its mean
  double level_rel = 0.02;      // sorted by V/omega, a gap wider than this share starts a new level
  int min_levels = 2;           // levels of V/omega needed for the split
  double min_span = 0.15;       // (max - min) / mean of the levels' V/omega needed
  double depth_span_m = 1e9;    // only points within this depth of the newest
  double bit_radius = 0.0;      // m: for eps = a1 / (pi a^2); 0: eps not given
  double confidence = 0.90;     // of the intervals (0.90, 0.95 or 0.99)
  double torque_cv_max = 0.4;   // max std / mean of the torque on bit within a window: beyond, stick-slip
  double change_rel = 0.10;     // a point's torque departing by more than this share of the predicted starts a change (0: off)
  int change_points = 2;        // departing points in a row that make a new formation
};

enum class OpStatus {
  Ok = 0,
  NoPoints = 1,       // no steady on-bottom window yet
  OneLevel = 2,       // all points at one level of V/omega: the split is not identifiable
  NarrowSpan = 3,     // the levels span too little V/omega
  Unphysical = 4,     // a1 or a2 negative: the torque on bit does not follow the law
  StickSlip = 5,      // no point yet, and on-bottom windows were left out for stick-slip
};
const char* op_status_text(OpStatus s);
// Student's t quantile of a two-sided interval of `confidence` (0.90, 0.95 or
// 0.99) with `dof` degrees of freedom (NaN for dof <= 0).
double t_quantile(double confidence, int dof);

struct OperatingPoint {
  double x = 0, tau = 0, depth = 0, wob = 0, t = 0;  // V/omega, mean torque on bit, mean depth, mean WOB, end time
  double d0 = NAN, d1 = NAN;                          // first and last depth of the window (NaN: unknown)
  double dev = NAN;  // its torque's departure from its formation's law when it came, a share (NaN: not told)
  bool outlier = false;  // departed alone (no change followed): left out of every fit
};

// Where a formation starts: its first point (an index among every point
// ever made) and its top (m), the midpoint of [top_lo, top_hi] (NaN for the
// first formation, or without depths).
struct FormationTop {
  int first = 0;
  double top = NAN, top_lo = NAN, top_hi = NAN;
};

struct OperatingFit {
  OpStatus status = OpStatus::NoPoints;
  int points = 0, levels = 0;
  double span = 0;  // (max - min) / mean of the levels' V/omega
  // NaN until identifiable: an estimate that does not deserve trust is not a number
  // (Unphysical: the numbers are given for diagnosis, the status says why not trusted).
  double a1 = NAN, a1_lo = NAN, a1_hi = NAN, a2 = NAN, a2_lo = NAN, a2_hi = NAN;  // N, N m
  double eps = NAN, eps_lo = NAN, eps_hi = NAN;                                    // Pa (NaN without a bit radius)
  int formation = 0;                                  // which formation (0 the first; changes since the start)
  double top = NAN, top_lo = NAN, top_hi = NAN;       // m, its top (NaN for the first)
};

class OperatingPoints {
 public:
  static constexpr int kMaxPoints = 256;     // newest kept; older fall out of the fit
  static constexpr int kMaxFormations = 32;  // newest formation tops kept
  static constexpr int kLookBack = 8;        // windows before a change's run that may belong to it
  explicit OperatingPoints(const OperatingPointParams& p = {});
  // Checks the settings; throws InputError naming the field.
  static void validate(const OperatingPointParams& p);
  // One sample: time (s), block velocity V (m/s), speed omega (rad/s; bit or
  // surface: their means agree in steady drilling), torque on bit (N m), on
  // bottom (0/1), bit depth (m; NaN: unknown), WOB (N; NaN: not logged).
  // Returns true when the sample closed a window into a new point.
  bool update(double t, double v, double omega, double tau_bit, bool on_bottom, double depth, double wob);
  // The current formation's fit (without points waiting to confirm a change).
  OperatingFit fit() const;
  // Formations kept, oldest first (1 + changes, at most kMaxFormations), and
  // the fit of formation i over its points still kept (the last: fit()).
  int formation_count() const { return changes_ + 1 < kMaxFormations ? changes_ + 1 : kMaxFormations; }
  OperatingFit formation_fit(int i) const;
  int changes() const { return changes_; }
  int point_count() const { return count_ < kMaxPoints ? count_ : kMaxPoints; }
  std::int64_t stick_slip_windows() const { return stick_slip_; }
  const OperatingPoint& point(int i) const;  // i in [0, point_count()), oldest first
  void reset();
  const OperatingPointParams& params() const { return p_; }
  // The run state (cpp/checkpoint.hpp's archive convention).
  template <class A>
  void serialize(A& a) {
    win_.serialize(a);
    a.io(tlast_), a.io(sd_), a.io(nd_), a.io(d0_), a.io(d1_);
    a.io_in(stick_slip_, std::int64_t(0), std::numeric_limits<std::int64_t>::max(), "stick_slip_");
    for (OperatingPoint& q : pts_) a.io(q.x), a.io(q.tau), a.io(q.depth), a.io(q.wob), a.io(q.t), a.io(q.d0), a.io(q.d1), a.io(q.dev), a.io(q.outlier);
    a.io_in(count_, 0, std::numeric_limits<int>::max(), "count_");
    for (FormationTop& f : tops_) a.io_in(f.first, 0, count_, "tops_.first"), a.io(f.top), a.io(f.top_lo), a.io(f.top_hi);
    a.io_in(changes_, 0, count_, "changes_");
    a.io_in(pend_, -1, count_ - 1, "pend_"), a.io_in(pend_n_, 0, p_.change_points - 1, "pend_n_");
    a.io_in(pend_sign_, -1, 1, "pend_sign_");
    if (a.reading()) check_restored();
  }

 private:
  void close_window();
  void detect_change();  // the newest point against its formation's law
  // After a checkpoint is read: the waiting run and the formation tops
  // consistent with the points kept (InputError "corrupted" otherwise).
  void check_restored() const;
  // The fit over the points with index (among all ever made) in [first, last) still kept.
  OperatingFit fit_range(int first, int last) const;
  const OperatingPoint& at(int k) const { return pts_[static_cast<std::size_t>(k % kMaxPoints)]; }
  OperatingPoint& at(int k) { return pts_[static_cast<std::size_t>(k % kMaxPoints)]; }
  int oldest() const { return count_ - point_count(); }  // index of the oldest point kept
  const FormationTop& top_of(int formation) const { return tops_[static_cast<std::size_t>(formation % kMaxFormations)]; }
  OperatingPointParams p_;
  // the current window: V, omega and the WOB by halves, the torque on bit
  // (cpp/steady_window.hpp); its depths here
  enum { kV = 0, kOmega = 1, kWob = 2 };
  SteadyWindow win_;
  double tlast_ = 0;
  double sd_ = 0;               // sum of the depths
  double d0_ = NAN, d1_ = NAN;  // the window's first and last finite depth
  std::int64_t stick_slip_ = 0;  // windows left out for stick-slip
  std::int64_t nd_ = 0;          // depths summed
  std::array<OperatingPoint, kMaxPoints> pts_{};
  int count_ = 0;  // points ever made (the ring's write position is count_ % kMaxPoints)
  std::array<FormationTop, kMaxFormations> tops_{};  // formation k's top at k % kMaxFormations
  int changes_ = 0;                                  // formation changes so far (the current formation's number)
  int pend_ = -1, pend_n_ = 0, pend_sign_ = 0;       // the run of departing points: first, length, side
};

}  // namespace drillcpp
