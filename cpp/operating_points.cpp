#include "operating_points.hpp"

#include <algorithm>
#include <cmath>

#include "errors.hpp"

namespace drillcpp {

// Tables to 30 degrees of freedom, then t_inf + (t_30 - t_inf) 30 / dof
// (within 0.1 % of the exact quantile beyond 30; tests/test_operating_points.py
// checks the table against scipy).
double t_quantile(double confidence, int dof) {
  static constexpr double t90[31] = {0,     6.314, 2.920, 2.353, 2.132, 2.015, 1.943, 1.895, 1.860, 1.833, 1.812,
                                     1.796, 1.782, 1.771, 1.761, 1.753, 1.746, 1.740, 1.734, 1.729, 1.725, 1.721,
                                     1.717, 1.714, 1.711, 1.708, 1.706, 1.703, 1.701, 1.699, 1.697};
  static constexpr double t95[31] = {0,     12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                     2.201, 2.179,  2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080,
                                     2.074, 2.069,  2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  static constexpr double t99[31] = {0,     63.657, 9.925, 5.841, 4.604, 4.032, 3.707, 3.499, 3.355, 3.250, 3.169,
                                     3.106, 3.055,  3.012, 2.977, 2.947, 2.921, 2.898, 2.878, 2.861, 2.845, 2.831,
                                     2.819, 2.807,  2.797, 2.787, 2.779, 2.771, 2.763, 2.756, 2.750};
  const double* t = confidence == 0.95 ? t95 : confidence == 0.99 ? t99 : t90;
  const double tinf = confidence == 0.95 ? 1.960 : confidence == 0.99 ? 2.576 : 1.645;
  if (dof <= 0) return NAN;
  if (dof <= 30) return t[dof];
  return tinf + (t[30] - tinf) * 30.0 / dof;
}

const char* op_status_text(OpStatus s) {
  switch (s) {
    case OpStatus::Ok: return "ok";
    case OpStatus::NoPoints:
      return "not identifiable: no steady window on bottom yet (V, RPM and WOB held for a window on bottom)";
    case OpStatus::OneLevel:
      return "not identifiable: every steady window is at one level of V/omega; change the ROP or the RPM "
             "(a step test) to split a1 and a2";
    case OpStatus::NarrowSpan:
      return "not identifiable: the levels of V/omega span too little (below min_span of their mean); "
             "hold levels further apart";
    case OpStatus::StickSlip:
      return "not identifiable: the bit is in stick-slip (the torque swings by more than torque_cv_max of its "
             "mean in every window on bottom), where mean torques do not follow a2 + a1 V/omega; raise the RPM "
             "or lower the WOB for the operating points";
    case OpStatus::Unphysical:
      return "not trusted: a1 or a2 comes out negative, so the torque on bit does not "
             "follow a2 + a1 V/omega here (side friction, tare, WOB or the string assumed wrong, or a bit "
             "that is not cutting as the law says)";
  }
  return "unknown status";
}

OperatingPoints::OperatingPoints(const OperatingPointParams& p) : p_(p) { validate(p); }

void OperatingPoints::validate(const OperatingPointParams& p) {
  auto pos = [](const char* f, double v) {
    if (!(v > 0) || !std::isfinite(v)) throw InputError(std::string(f) + " = " + fmt_num(v) + " must be > 0");
  };
  pos("operating_points.window_s", p.window_s);
  pos("operating_points.steady_rel", p.steady_rel);
  pos("operating_points.wob_drift_rel", p.wob_drift_rel);
  pos("operating_points.level_rel", p.level_rel);
  pos("operating_points.min_span", p.min_span);
  pos("operating_points.depth_span_m", p.depth_span_m);
  pos("operating_points.torque_cv_max", p.torque_cv_max);
  if (!(p.change_rel >= 0) || !(p.change_rel <= 10))
    throw InputError("operating_points.change_rel = " + fmt_num(p.change_rel) +
                     " must be in [0, 10] (a share of the torque on bit, 0.10 is 10 %; 0: no formation changes)");
  if (p.change_points < 1 || p.change_points > 64)
    throw InputError("operating_points.change_points = " + std::to_string(p.change_points) +
                     " must be in [1, 64] (departing windows in a row that make a new formation)");
  if (!(p.bit_radius >= 0) || !std::isfinite(p.bit_radius) || p.bit_radius > 1.0)
    throw InputError("operating_points.bit_radius = " + fmt_num(p.bit_radius) +
                     " m must be in [0, 1] (0: no eps); a diameter in inches?");
  if (p.min_levels < 2 || p.min_levels > 64)
    throw InputError("operating_points.min_levels = " + std::to_string(p.min_levels) +
                     " must be in [2, 64] (two levels of V/omega are the fewest that split a1 and a2)");
  if (p.confidence != 0.90 && p.confidence != 0.95 && p.confidence != 0.99)
    throw InputError("operating_points.confidence = " + fmt_num(p.confidence) + " must be 0.90, 0.95 or 0.99");
}

void OperatingPoints::reset() {
  win_.close();
  count_ = 0;
  stick_slip_ = 0;
  tops_.fill(FormationTop{});
  changes_ = 0;
  pend_ = -1, pend_n_ = 0, pend_sign_ = 0;
}

const OperatingPoint& OperatingPoints::point(int i) const {
  const int first = count_ < kMaxPoints ? 0 : count_ % kMaxPoints;
  return pts_[static_cast<std::size_t>((first + i) % kMaxPoints)];
}

bool OperatingPoints::update(double t, double v, double omega, double tau_bit, bool on_bottom, double depth,
                             double wob) {
  const bool valid = std::isfinite(t) && std::isfinite(v) && std::isfinite(omega) && std::isfinite(tau_bit) &&
                     on_bottom && v > 0 && omega > 0 && (!win_.open() || t > tlast_);
  if (!valid) {
    win_.close();  // the window ends without a point
    return false;
  }
  if (!win_.open()) {
    win_.start(t);
    sd_ = 0;
    nd_ = 0;
    d0_ = d1_ = NAN;
  }
  tlast_ = t;
  win_.add(t, p_.window_s, {v, omega, wob}, tau_bit);
  if (std::isfinite(depth)) {
    sd_ += depth, ++nd_;
    if (!std::isfinite(d0_)) d0_ = depth;
    d1_ = depth;
  }
  if (!win_.full(t, p_.window_s)) return false;
  const int before = count_;
  close_window();
  win_.close();
  return count_ != before;
}

void OperatingPoints::close_window() {
  if (!win_.halves(kV)) return;  // samples too sparse for two halves
  const double mv = win_.mean(kV), mw = win_.mean(kOmega);
  if (!(win_.drift(kV) <= p_.steady_rel) || !(win_.drift(kOmega) <= p_.steady_rel)) return;
  double wob = NAN;
  if (win_.halves(kWob)) {
    wob = win_.mean(kWob);
    if (!(win_.drift(kWob) <= p_.wob_drift_rel)) return;  // WOB still building: not steady
  }
  const double tau = win_.torque_mean();
  if (!(win_.torque_sd() <= p_.torque_cv_max * std::abs(tau))) {  // stick-slip: the mean is not the law's
    ++stick_slip_;
    return;
  }
  OperatingPoint& pt = pts_[static_cast<std::size_t>(count_ % kMaxPoints)];
  pt = {mv / mw, tau, nd_ > 0 ? sd_ / static_cast<double>(nd_) : NAN, wob, tlast_, d0_, d1_, NAN, false};
  ++count_;
  detect_change();
}

void OperatingPoints::detect_change() {
  if (!(p_.change_rel > 0)) return;
  const int newest = count_ - 1;
  const int first = std::max(top_of(changes_).first, oldest());
  const int upto = pend_ >= 0 ? pend_ : newest;  // the formation's points that follow its law
  const OperatingPoint& q = at(newest);
  const OperatingFit f = fit_range(first, upto);
  double pred = NAN;
  if (f.status == OpStatus::Ok) {
    pred = f.a2 + f.a1 * q.x;
  } else {  // no line (or one not trusted): the mean of the points at the new point's level
    double s = 0;
    int n = 0;
    for (int k = first; k < upto; ++k)
      if (!at(k).outlier && std::abs(at(k).x - q.x) <= p_.level_rel * q.x) s += at(k).tau, ++n;
    if (n > 0) pred = s / n;
  }
  if (!std::isfinite(pred)) {  // nothing to tell it by: a waiting run joins the fit
    pend_ = -1, pend_n_ = 0;
    return;
  }
  // A run starts beyond change_rel and goes on beyond half of it, on its side
  // (hysteresis: a change that shows 15 % in one window may show 12 % in the next).
  const double r = (q.tau - pred) / std::abs(pred);
  at(newest).dev = r;
  const int side = r > 0 ? 1 : -1;
  const bool goes_on = pend_ >= 0 && side == pend_sign_ && std::abs(r) > 0.5 * p_.change_rel;
  if (!goes_on && !(std::abs(r) > p_.change_rel)) {  // follows the law: a waiting run was an outlier
    for (int k = std::max(pend_, first); pend_ >= 0 && k < newest; ++k) at(k).outlier = true;
    pend_ = -1, pend_n_ = 0;
    return;
  }
  if (!goes_on) {  // a new run; one waiting on the other side departed alone: outliers
    for (int k = std::max(pend_, first); pend_ >= 0 && k < newest; ++k) at(k).outlier = true;
    pend_ = newest, pend_n_ = 0, pend_sign_ = side;
  }
  if (++pend_n_ < p_.change_points) return;
  // The new formation began where the departure did: the windows just before
  // the run that departed on its side by more than half of change_rel (a
  // change too small at their level to start a run) belong to it: by their
  // departure when they came, or by the one against the old formation's law
  // without the last kLookBack windows before the run, where that law holds
  // (windows of the new rock already in the old fit pull it their way).
  const int c0 = std::max(first + 1, pend_ - kLookBack);
  const OperatingFit old = fit_range(first, c0);
  const auto departs = [&](int k) {
    const OperatingPoint& w = at(k);
    const double pred = old.a2 + old.a1 * w.x;
    const double again = old.status == OpStatus::Ok ? (w.tau - pred) / std::abs(pred) : NAN;
    return w.dev * pend_sign_ > 0.5 * p_.change_rel || again * pend_sign_ > 0.5 * p_.change_rel;
  };
  while (pend_ - 1 >= c0 && departs(pend_ - 1)) --pend_;
  FormationTop top;
  top.first = pend_;
  top.top_hi = at(pend_).d0;
  top.top_lo = pend_ - 1 >= first ? at(pend_ - 1).d1 : top.top_hi;
  if (!std::isfinite(top.top_lo)) top.top_lo = top.top_hi;
  if (!std::isfinite(top.top_hi)) top.top_hi = top.top_lo;  // a window without depths: the other bound
  top.top = 0.5 * (top.top_lo + top.top_hi);
  ++changes_;
  tops_[static_cast<std::size_t>(changes_ % kMaxFormations)] = top;
  pend_ = -1, pend_n_ = 0;
}

void OperatingPoints::check_restored() const {
  const auto bad = [](const std::string& what) { throw InputError("checkpoint: operating points: " + what + " (corrupted)"); };
  if (pend_ >= 0 && (pend_ < std::max(top_of(changes_).first, oldest()) || (pend_sign_ != 1 && pend_sign_ != -1)))
    bad("a waiting run outside the current formation's points kept");
  for (int k = std::max(1, changes_ + 1 - kMaxFormations + 1); k <= changes_; ++k)
    if (!(top_of(k).first > top_of(k - 1).first)) bad("formation tops out of order");
}

OperatingFit OperatingPoints::fit() const {
  OperatingFit f = fit_range(top_of(changes_).first, pend_ >= 0 ? pend_ : count_);
  if (f.status == OpStatus::NoPoints && stick_slip_ > 0 && point_count() == 0) f.status = OpStatus::StickSlip;
  return f;
}

OperatingFit OperatingPoints::formation_fit(int i) const {
  const int k = changes_ + 1 - formation_count() + i;  // the formation's number
  if (i < 0 || i >= formation_count()) return OperatingFit{};
  if (k == changes_) return fit();
  return fit_range(top_of(k).first, top_of(k + 1).first);
}

OperatingFit OperatingPoints::fit_range(int first, int last) const {
  OperatingFit f;
  // which formation: the newest whose first point is at or before `first`
  for (int k = changes_; k >= 0 && k > changes_ - kMaxFormations; --k)
    if (top_of(k).first <= first) {
      f.formation = k;
      f.top = top_of(k).top, f.top_lo = top_of(k).top_lo, f.top_hi = top_of(k).top_hi;
      break;
    }
  first = std::max(first, oldest());
  last = std::min(last, count_);
  if (last <= first) return f;
  // The points of the recent depth interval, in order of V/omega, grouped into levels.
  const double newest = at(last - 1).depth;
  std::array<int, kMaxPoints> idx{};
  int m = 0;
  for (int k = first; k < last; ++k) {
    const double d = at(k).depth;
    if (!at(k).outlier && (!std::isfinite(newest) || !std::isfinite(d) || std::abs(newest - d) <= p_.depth_span_m))
      idx[m++] = k;
  }
  if (m == 0) return f;  // every point kept in the range an outlier
  auto point = [this](int k) -> const OperatingPoint& { return at(k); };
  std::sort(idx.begin(), idx.begin() + m, [&](int a, int b) { return point(a).x < point(b).x; });
  std::array<double, kMaxPoints> lx{}, ly{};
  std::array<int, kMaxPoints> ln{};
  int L = 0;
  double within = 0;  // sum of squares of window torques about their level's mean
  for (int j = 0; j < m;) {
    int k = j;
    double sx = 0, sy = 0;
    // a level: points each within level_rel of the previous (a gap wider than that starts the next)
    do sx += point(idx[k]).x, sy += point(idx[k]).tau, ++k;
    while (k < m && point(idx[k]).x <= point(idx[k - 1]).x * (1.0 + p_.level_rel));
    const int cnt = k - j;
    lx[L] = sx / cnt, ly[L] = sy / cnt, ln[L] = cnt;
    for (int q = j; q < k; ++q) within += (point(idx[q]).tau - ly[L]) * (point(idx[q]).tau - ly[L]);
    ++L;
    j = k;
  }
  f.points = m;
  f.levels = L;
  double xmin = lx[0], xmax = lx[0], xbar = 0, ybar = 0;
  for (int j = 0; j < L; ++j) xmin = std::min(xmin, lx[j]), xmax = std::max(xmax, lx[j]), xbar += lx[j], ybar += ly[j];
  xbar /= L, ybar /= L;
  f.span = (xmax - xmin) / xbar;
  if (L < p_.min_levels) return f.status = OpStatus::OneLevel, f;
  if (f.span < p_.min_span) return f.status = OpStatus::NarrowSpan, f;
  double sxx = 0, sxy = 0;
  for (int j = 0; j < L; ++j) sxx += (lx[j] - xbar) * (lx[j] - xbar), sxy += (lx[j] - xbar) * (ly[j] - ybar);
  f.a1 = sxy / sxx;
  f.a2 = ybar - f.a1 * xbar;
  // The variance of a level's mean: with more than two levels, their scatter
  // about the line (L - 2 degrees of freedom), which holds the bit's
  // departures from the rate law as well as the noise; with two, the line
  // goes through both, and only the windows' scatter within their levels
  // over the windows per level (harmonic mean) is left (m - L degrees).
  double lack = 0;
  for (int j = 0; j < L; ++j) lack += std::pow(ly[j] - (f.a2 + f.a1 * lx[j]), 2);
  double inv_n = 0;
  for (int j = 0; j < L; ++j) inv_n += 1.0 / ln[j];
  const double nh = L / inv_n;
  const double var = L > 2 ? lack / (L - 2) : m > L ? within / (m - L) / nh : 0.0;
  const int dof = L > 2 ? L - 2 : m - L;
  const double tq = t_quantile(p_.confidence, dof);
  const double se1 = std::sqrt(var / sxx), se2 = std::sqrt(var * (1.0 / L + xbar * xbar / sxx));
  f.a1_lo = f.a1 - tq * se1, f.a1_hi = f.a1 + tq * se1;
  f.a2_lo = f.a2 - tq * se2, f.a2_hi = f.a2 + tq * se2;
  if (!(var > 0) || dof <= 0) f.a1_lo = f.a1_hi = f.a2_lo = f.a2_hi = NAN;  // two single windows: no interval
  const double area = M_PI * p_.bit_radius * p_.bit_radius;
  f.eps = area > 0 ? f.a1 / area : NAN;
  f.eps_lo = area > 0 ? f.a1_lo / area : NAN;
  f.eps_hi = area > 0 ? f.a1_hi / area : NAN;
  // A negative coefficient is not the law (a1 = pi a^2 eps and a2 = mu_gamma
  // a^2 l sigma are positive), even when its interval reaches above 0: the
  // numbers stay for diagnosis, the status says they are not trusted.
  f.status = f.a1 < 0 || f.a2 < 0 ? OpStatus::Unphysical : OpStatus::Ok;
  return f;
}

// A member added to OperatingPoints must be listed in serialize() (or be a
// setting in OperatingPointParams); then update this size
// (tests/cpp/test_checkpoint.cpp checks that a restored copy continues bit for bit).
static_assert(sizeof(OperatingPoints) == sizeof(OperatingPointParams) + 19664,
              "OperatingPoints changed: list the new member in serialize(), then update this size");

}  // namespace drillcpp
