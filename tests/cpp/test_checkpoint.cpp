// Checkpoints (drillcpp_obs_load, format 4): a checkpoint resumes exactly or
// is refused with a message, never crashes and never resumes a changed state
// silently.
// 0. Each piece of the observer (cpp/obs_*.hpp) restored alone: an observer
//    copied mid-run, with one piece replaced by that piece of a fresh
//    observer loaded from the checkpoint, continues bit for bit like the
//    original (rows, then the checkpoint bytes); a member a piece's
//    serialize() leaves out shows here, naming the piece; and what each
//    piece's getters show equals, value for value, what the saved observer
//    shows (a member that matters only now and then). Three runs on the
//    paper case through off-bottom tuning, dropouts, spikes, a gap, on-bottom
//    tuning, a join on bottom (the warm start's pending bit level) and a
//    lock-up, every update deferred (windows pending at each save).
// 1. One bit flipped at every 7th byte (header and payload): every flip is
//    refused, and the refusals leave the observer as it was (its rows after
//    them are those of an observer that never saw them, bit for bit).
// 2. Every count, index, phase and flag the payload holds (found by a field
//    map: Observer::serialize run over an archive that records offsets) set
//    just outside its range, with the checksum recomputed as an attacker or a
//    buggy writer would: refused, with a message naming the field.
// 3. One bit flipped at every 7th byte with the checksum recomputed: accepted
//    or refused; if accepted, 50 more samples run with documented statuses.
// Run from the source root (it loads cases/well_b.toml).
#include <drillcpp.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "case_loader.hpp"
#include "case_spec.hpp"
#include "checkpoint.hpp"
#include "observer.hpp"
#include "observer_params.hpp"
#include "operating_points.hpp"
#include "require.hpp"
#include "rig_rows.hpp"
#include "rig_state.hpp"
#include "simulator.hpp"

using drillcpp::CheckpointHeader;

// The offsets of the payload's range-checked fields and flags.
struct FieldMap {
  struct Field {
    std::size_t at, size;
    std::string name;
    long double lo, hi;
    bool is_signed;
  };
  std::size_t pos = 0;
  std::vector<Field> fields;
  bool reading() const { return false; }
  template <class T>
  void io(T&) { pos += sizeof(T); }
  void io(bool&) { fields.push_back({pos, 1, "flag", 0, 1, false}), pos += 1; }
  template <class T, std::size_t N>
  void io(T (&a)[N]) { for (T& x : a) io(x); }
  void io(std::vector<double>& v) { pos += 8 + 8 * v.size(); }
  void io(Eigen::ArrayXd& a) { pos += 8 + 8 * static_cast<std::size_t>(a.size()); }
  void io(Eigen::Map<Eigen::ArrayXd> a) { pos += 8 + 8 * static_cast<std::size_t>(a.size()); }
  template <class T>
  void io_in(T&, T lo, T hi, const char* what) {
    fields.push_back({pos, sizeof(T), what, static_cast<long double>(lo), static_cast<long double>(hi),
                      std::is_signed_v<T>});
    pos += sizeof(T);
  }
};

static void reseal(std::vector<unsigned char>& ck) {
  CheckpointHeader h;
  std::memcpy(&h, ck.data(), sizeof h);
  h.checksum = drillcpp::checkpoint_checksum(ck.data(), ck.size());
  std::memcpy(ck.data(), &h, sizeof h);
}

// Writes v (an integer of `size` bytes, little-endian as the machine stores it) at p.
static void put(unsigned char* p, std::size_t size, long double v, bool is_signed) {
  if (size == 1) { const unsigned char b = static_cast<unsigned char>(v); std::memcpy(p, &b, 1); return; }
  if (size == 4) {
    if (is_signed) { const std::int32_t x = static_cast<std::int32_t>(v); std::memcpy(p, &x, 4); }
    else { const std::uint32_t x = static_cast<std::uint32_t>(v); std::memcpy(p, &x, 4); }
    return;
  }
  REQUIRE(size == 8);
  if (is_signed) { const std::int64_t x = static_cast<std::int64_t>(v); std::memcpy(p, &x, 8); }
  else { const std::uint64_t x = static_cast<std::uint64_t>(v); std::memcpy(p, &x, 8); }
}

static long double type_min(std::size_t size, bool is_signed) {
  if (!is_signed) return 0;
  return size == 4 ? std::numeric_limits<std::int32_t>::min() : std::numeric_limits<std::int64_t>::min();
}
static long double type_max(std::size_t size, bool is_signed) {
  if (size == 1) return 255;
  if (size == 4) return is_signed ? std::numeric_limits<std::int32_t>::max() : std::numeric_limits<std::uint32_t>::max();
  return is_signed ? static_cast<long double>(std::numeric_limits<std::int64_t>::max())
                   : static_cast<long double>(std::numeric_limits<std::uint64_t>::max());
}

// A checkpoint of o's state (o syncs its deferred work: pass a copy).
static std::vector<unsigned char> state_of(drillcpp::Observer& o) {
  drillcpp::Archive measure(drillcpp::Archive::kMeasure, nullptr, 0);
  o.serialize(measure);
  std::vector<unsigned char> b(measure.used());
  drillcpp::Archive out(drillcpp::Archive::kWrite, b.data(), b.size());
  o.serialize(out);
  return b;
}

// The rows of `n` more samples from row `from` (deferred updates), then the state.
static std::vector<double> rows_and_state(drillcpp::Observer& o, const std::vector<double>& meas, std::size_t from,
                                          std::size_t n) {
  std::vector<double> est((n + 1) * drillcpp::kEstColumns, 0.0), m(drillcpp::kMeasColumns);
  const std::size_t rows = meas.size() / drillcpp::kMeasColumns;
  for (std::size_t i = from; i < std::min(rows, from + n); ++i) {
    std::copy_n(&meas[i * drillcpp::kMeasColumns], drillcpp::kMeasColumns, m.data());
    o.update(m.data(), &est[(i - from) * drillcpp::kEstColumns], true);
  }
  const std::vector<unsigned char> st = state_of(o);
  for (unsigned char b : st) est.push_back(b);
  return est;
}

static bool same(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// One run (section 0): saves every `every` rows; at each, every piece restored alone.
static int pieces_restore(const char* what, const drillcpp::CaseSpec& spec, const drillcpp::ObserverParams& params,
                          const std::vector<double>& meas, std::size_t every, unsigned want_events) {
  using drillcpp::Observer;
  Observer run(spec, params);
  const std::size_t rows = meas.size() / drillcpp::kMeasColumns, ahead = 300;
  std::vector<double> m(drillcpp::kMeasColumns), est(drillcpp::kEstColumns);
  const char* names[] = {"input conditioning", "health", "supervisor", "adaptive laws", "windowed stepper",
                         "split from operating points", "friction windows"};
  int saves = 0, pending = 0, with_points = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    if (i > 0 && i % every == 0) {
      ++saves;
      pending += run.deferred_pending();
      Observer saved = run;  // the checkpoint syncs its copy's deferred work, not run's
      const std::vector<unsigned char> st = state_of(saved);
      Observer fresh(spec, params);
      drillcpp::Archive in(drillcpp::Archive::kRead, const_cast<unsigned char*>(st.data()), st.size());
      fresh.serialize(in);
      REQUIRE(in.used() == st.size());
      // What each piece shows of its state, restored against saved (which
      // the checkpoint brought up to date): equal, value for value.
      {
        const Observer::Pieces p = saved.pieces(), q = fresh.pieces();
        const double shown[][2] = {
            {p.stepper.bit().omega, q.stepper.bit().omega}, {p.stepper.bit().tau, q.stepper.bit().tau},
            {p.stepper.bit().angle, q.stepper.bit().angle}, {p.stepper.e(), q.stepper.e()},
            {p.stepper.tau_top(), q.stepper.tau_top()}, {p.stepper.omega_top(), q.stepper.omega_top()},
            {p.input.omega_f(), q.input.omega_f()}, {p.input.omega_hold(), q.input.omega_hold()},
            {p.input.tau0_hold(), q.input.tau0_hold()}, {p.input.have_speed() * 1.0, q.input.have_speed() * 1.0},
            {p.input.w_avg(), q.input.w_avg()}, {p.input.w_dev(), q.input.w_dev()}, {p.input.tau_avg(), q.input.tau_avg()},
            {p.laws.mu_s(), q.laws.mu_s()}, {p.laws.mu_k(), q.laws.mu_k()}, {p.laws.a1(), q.laws.a1()},
            {p.laws.a2(), q.laws.a2()}, {p.laws.a1_excited() * 1.0, q.laws.a1_excited() * 1.0},
            {p.laws.recovering() * 1.0, q.laws.recovering() * 1.0}, {p.laws.mu_s_seen() * 1.0, q.laws.mu_s_seen() * 1.0},
            {static_cast<double>(p.supervisor.phase()), static_cast<double>(q.supervisor.phase())},
            {p.supervisor.axial_info() * 1.0, q.supervisor.axial_info() * 1.0},
            {static_cast<double>(p.supervisor.changes()), static_cast<double>(q.supervisor.changes())},
            {static_cast<double>(p.health.event_count()), static_cast<double>(q.health.event_count())},
            {p.laws.a1_pinned() * 1.0, q.laws.a1_pinned() * 1.0},
            {static_cast<double>(p.split.points()), static_cast<double>(q.split.points())},
            {static_cast<double>(p.split.fit().status), static_cast<double>(q.split.fit().status)},
            {p.friction.interval().lo, q.friction.interval().lo}, {p.friction.interval().hi, q.friction.interval().hi},
            {static_cast<double>(p.friction.interval().windows), static_cast<double>(q.friction.interval().windows)}};
        with_points += p.split.points() > 0;
        for (std::size_t k = 0; k < sizeof shown / sizeof shown[0]; ++k)
          if (std::memcmp(&shown[k][0], &shown[k][1], sizeof(double)) != 0) {
            std::fprintf(stderr, "%s: value %zu of the pieces' getters differs after a restore at row %zu\n", what, k, i);
            return 1;
          }
      }
      Observer a = run;
      const std::vector<double> want = rows_and_state(a, meas, i, ahead);
      for (int k = 0; k < 7; ++k) {
        Observer c = run;
        Observer::Pieces to = c.pieces(), from = fresh.pieces();
        switch (k) {
          case 0: to.input = from.input; break;
          case 1: to.health = from.health; break;
          case 2: to.supervisor = from.supervisor; break;
          case 3: to.laws = from.laws; break;
          case 4: to.stepper = from.stepper; break;
          case 5: to.split = from.split; break;
          default: to.friction = from.friction; break;
        }
        if (!same(rows_and_state(c, meas, i, ahead), want)) {
          std::fprintf(stderr, "%s: the %s restored alone at row %zu differs: a member missing from its serialize()\n",
                       what, names[k], i);
          return 1;
        }
      }
      Observer whole = fresh;
      if (!same(rows_and_state(whole, meas, i, ahead), want)) {
        std::fprintf(stderr, "%s: the observer restored at row %zu differs from the uninterrupted run\n", what, i);
        return 1;
      }
    }
    std::copy_n(&meas[i * drillcpp::kMeasColumns], drillcpp::kMeasColumns, m.data());
    run.update(m.data(), est.data(), true);
  }
  unsigned seen = 0;
  for (std::int64_t e = 0; e < run.event_count(); ++e) seen |= static_cast<unsigned>(run.event(e).code);
  if ((seen & want_events) != want_events) {
    std::fprintf(stderr, "%s: events 0x%x, the scenario needs 0x%x\n", what, seen, want_events);
    return 1;
  }
  REQUIRE(pending > 0);
  std::printf("%s: %d saves (%d with deferred windows, %d with operating points), each piece restored alone "
              "continues bit for bit\n", what, saves, pending, with_points);
  return 0;
}

// The paper case on a coarse grid: truth rows to measurement rows from t0 on
// (speed, top torque, ROP, depths, WOB), with dropouts, spikes and a gap.
// The disturbances start at row `at` (the dropout; the gap of `gap` rows 500 rows later;
// `dead_off`: a dead speed sensor off bottom too).
static std::vector<double> paper_log(const drillcpp::CaseSpec& spec, double t0, double duration, std::size_t at = 300,
                                     std::size_t gap = 50, bool dead_off = false) {
  drillcpp::Simulator sim(spec);
  const auto n = static_cast<std::size_t>(std::lround(duration / spec.grid.sample_s));
  std::vector<double> out(drillcpp::kSimColumns), meas;
  std::size_t skipped = 0;
  double held = NAN, held_tq = NAN;
  for (std::size_t i = 0; i < n; ++i) {
    sim.step(nullptr, out.data());
    if (out[drillcpp::kColTime] < t0) continue;
    const std::size_t r = meas.size() / drillcpp::kMeasColumns + skipped;
    if (r >= at + 500 && r < at + 500 + gap) {  // a gap (beyond dropout_gap_s)
      ++skipped;
      continue;
    }
    double m[drillcpp::kMeasColumns] = {out[drillcpp::kColTime], out[drillcpp::kColOmegaTD], out[drillcpp::kColTauTop],
                                        out[drillcpp::kColRop],  out[drillcpp::kColBitDepth], out[drillcpp::kColHoleDepth],
                                        out[drillcpp::kColWob],  NAN};
    // A dead speed sensor for 14 s on bottom; and off bottom a frozen feed
    // (speed and torque repeat for 10.5 s: not a dead sensor, which only the
    // torque range kept since the speed froze tells).
    const bool frozen = dead_off && r >= 955 && r < 1480;
    const bool dead = (r >= at + 1500 && r < at + 2200) || frozen;
    if (frozen) m[drillcpp::kMeasTorque] = held_tq;
    if (r >= at && r < at + 20) m[drillcpp::kMeasOmega] = m[drillcpp::kMeasTorque] = NAN;  // a dropout
    if (r >= at && r % 211 == 100 && !dead) m[drillcpp::kMeasTorque] *= 40;             // spikes, two in a row
    if (r >= at && r % 211 == 101 && !dead) m[drillcpp::kMeasTorque] *= 40;
    if (r == at + 903 && !dead) m[drillcpp::kMeasOmega] *= 30;
    if (dead) m[drillcpp::kMeasOmega] = held;
    held = m[drillcpp::kMeasOmega];
    held_tq = m[drillcpp::kMeasTorque];
    meas.insert(meas.end(), m, m + drillcpp::kMeasColumns);
  }
  return meas;
}

static int pieces() {
  drillcpp::CaseSpec spec;
  drillcpp::ObserverParams params;
  drillcpp::load_case_file("cases/paper_1750m.toml", spec, params);
  spec.grid.cells = 0;
  spec.grid.cell_size = 10.0;
  spec.grid.sample_s = 0.02;
  using namespace drillcpp;
  int bad = 0;
  // From rest: off-bottom tuning, the dropout, spikes, the gap, tagging, on-bottom tuning.
  // (The gap of 3 s is longer than the open loop's two round trips: lost, re-initialised.)
  bad |= pieces_restore("from rest", spec, params, paper_log(spec, 0.0, 70.0, 300, 150, true), 53,
                        kFlagGap | kFlagSpike | kFlagWarmStart | kFlagDeadSpeed);
  // Joined while drilling: the warm start's bit level pending for its first seconds.
  bad |= pieces_restore("joined on bottom", spec, params, paper_log(spec, 40.0, 75.0), 29, kFlagWarmStart | kFlagSpike);
  // Joined at rest with a2 far too high: the model bit sticks, a lock-up.
  // (The disturbances after it: a dropout or gap would restart its timer.)
  ObserverParams stuck = params;
  stuck.start = ObsStart::Rest;
  stuck.mu_static = 0.42;
  stuck.mu_kinetic = 0.29;
  stuck.a1 = 1e6;
  stuck.a2 = 9e4;
  bad |= pieces_restore("lock-up", spec, stuck, paper_log(spec, 40.0, 110.0, 1800), 61, kFlagLockup | kFlagSpike);
  return bad;
}

// The same convention outside the observer: a RigState or OperatingPoints
// restored from its serialize() at every `every`-th row continues like the
// original for `ahead` rows (step(obj, row, out) writes `cols` values).
template <class T, class Step>
static int restore_midway(const char* what, const T& proto, std::size_t rows, std::size_t every, std::size_t cols,
                          Step step) {
  T run = proto;
  std::vector<double> a(cols), b(cols);
  const std::size_t ahead = 200;
  int saves = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    if (i > 0 && i % every == 0) {
      ++saves;
      drillcpp::Archive measure(drillcpp::Archive::kMeasure, nullptr, 0);
      run.serialize(measure);
      std::vector<unsigned char> st(measure.used());
      drillcpp::Archive out(drillcpp::Archive::kWrite, st.data(), st.size());
      run.serialize(out);
      T fresh = proto, copy = run;
      drillcpp::Archive in(drillcpp::Archive::kRead, st.data(), st.size());
      fresh.serialize(in);
      for (std::size_t j = i; j < std::min(rows, i + ahead); ++j) {
        step(copy, j, a.data());
        step(fresh, j, b.data());
        if (std::memcmp(a.data(), b.data(), cols * sizeof(double)) != 0) {
          std::fprintf(stderr, "%s restored at row %zu differs at row %zu: a member missing from its serialize()\n",
                       what, i, j);
          return 1;
        }
      }
    }
    step(run, i, a.data());
  }
  std::printf("%s: %d saves, each restored copy continues bit for bit\n", what, saves);
  return 0;
}

static int other_states() {
  const RigLog g = scripted_rig_log();
  int bad = restore_midway("rig state", drillcpp::RigState(), g.n(), 37, drillcpp::kRigOutputs,
                           [&](drillcpp::RigState& r, std::size_t i, double* out) {
                             r.update(&g.rows[i * drillcpp::kRigInputs], out);
                           });
  // Operating points: three levels of V and omega, 40 s each, twice, torque on the rate law.
  const double lv[3] = {0.004, 0.008, 0.006}, lw[3] = {6.0, 7.5, 5.0};
  bad |= restore_midway("operating points", drillcpp::OperatingPoints(), 2400, 113, 6,
                        [&](drillcpp::OperatingPoints& op, std::size_t i, double* out) {
                          const double t = 0.1 * static_cast<double>(i);
                          const int k = static_cast<int>(i / 400) % 3;
                          const double v = lv[k], w = lw[k] * (1 + 0.2 * std::sin(3.0 * t));
                          out[0] = op.update(t, v, w, 3000 + 1e6 * v / w, true, 1000 + t * v, 1e5) ? 1.0 : 0.0;
                          const drillcpp::OperatingFit f = op.fit();
                          out[1] = f.points, out[2] = static_cast<double>(f.status), out[3] = f.a1, out[4] = f.a2;
                          out[5] = op.point_count() ? op.point(op.point_count() - 1).tau : 0.0;
                        });
  return bad;
}

int main() {
  if (pieces() != 0 || other_states() != 0) return 1;
  const char* path = "cases/well_b.toml";
  drillcpp_case* c = nullptr;
  REQUIRE(drillcpp_case_load_file(path, &c) == DRILLCPP_OK);
  drillcpp_sim* s = nullptr;
  REQUIRE(drillcpp_sim_create(c, &s) == DRILLCPP_OK);
  const int n = 3000;
  std::vector<double> out(static_cast<std::size_t>(n) * DRILLCPP_SIM_COLUMNS);
  REQUIRE(drillcpp_sim_run(s, n, nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
  std::vector<double> meas(static_cast<std::size_t>(n) * DRILLCPP_MEAS_COLUMNS, NAN);
  for (int i = 0; i < n; ++i) {
    const double* r = &out[i * DRILLCPP_SIM_COLUMNS];
    double* m = &meas[i * DRILLCPP_MEAS_COLUMNS];
    m[DRILLCPP_MEAS_TIME] = r[DRILLCPP_COL_TIME];
    m[DRILLCPP_MEAS_OMEGA_TD] = r[DRILLCPP_COL_OMEGA_TD];
    m[DRILLCPP_MEAS_TORQUE] = (i % 97 == 5) ? 1e9 : r[DRILLCPP_COL_TAU_MOTOR];  // spikes: a counter in the state
  }
  drillcpp_obs *o = nullptr, *ref = nullptr;
  REQUIRE(drillcpp_obs_create(c, &o) == DRILLCPP_OK);
  REQUIRE(drillcpp_obs_create(c, &ref) == DRILLCPP_OK);
  std::vector<double> est(static_cast<std::size_t>(n) * DRILLCPP_EST_COLUMNS), est_ref(est.size());
  const int half = 2000;
  REQUIRE(drillcpp_obs_run(o, half, meas.data(), DRILLCPP_MEAS_COLUMNS, est.data(), DRILLCPP_EST_COLUMNS) == DRILLCPP_OK);
  REQUIRE(drillcpp_obs_run(ref, half, meas.data(), DRILLCPP_MEAS_COLUMNS, est_ref.data(), DRILLCPP_EST_COLUMNS) ==
          DRILLCPP_OK);
  size_t size = 0, written = 0;
  REQUIRE(drillcpp_obs_save(o, nullptr, 0, &size) == DRILLCPP_OK);
  std::vector<unsigned char> good(size);
  REQUIRE(drillcpp_obs_save(o, good.data(), good.size(), &written) == DRILLCPP_OK && written == size);
  REQUIRE(drillcpp_obs_load(o, good.data(), good.size()) == DRILLCPP_OK);  // the untouched one loads

  // 1. flips, checksum as written: all refused, the observer untouched.
  long flips = 0;
  for (std::size_t at = 0; at < good.size(); at += 7, ++flips) {
    std::vector<unsigned char> bad = good;
    bad[at] ^= static_cast<unsigned char>(1u << (at % 8));
    const int st = drillcpp_obs_load(o, bad.data(), bad.size());
    if (st != DRILLCPP_ERR_INVALID) {
      std::fprintf(stderr, "flip at byte %zu: status %d (%s)\n", at, st, drillcpp_obs_errmsg(o));
      REQUIRE(false);
    }
    REQUIRE(std::strlen(drillcpp_obs_errmsg(o)) > 0);
  }
  REQUIRE(drillcpp_obs_run(o, n - half, &meas[half * DRILLCPP_MEAS_COLUMNS], DRILLCPP_MEAS_COLUMNS,
                           &est[half * DRILLCPP_EST_COLUMNS], DRILLCPP_EST_COLUMNS) == DRILLCPP_OK);
  REQUIRE(drillcpp_obs_run(ref, n - half, &meas[half * DRILLCPP_MEAS_COLUMNS], DRILLCPP_MEAS_COLUMNS,
                           &est_ref[half * DRILLCPP_EST_COLUMNS], DRILLCPP_EST_COLUMNS) == DRILLCPP_OK);
  REQUIRE(std::memcmp(est.data(), est_ref.data(), est.size() * sizeof(double)) == 0);
  std::printf("%ld one-bit flips over %zu bytes: all refused, the observer unchanged\n", flips, good.size());

  // 2. each range-checked field just outside its range, resealed.
  drillcpp::CaseSpec spec;
  drillcpp::ObserverParams params;
  drillcpp::load_case_file(path, spec, params);
  drillcpp::Observer probe(spec, params);
  FieldMap map;
  probe.serialize(map);
  REQUIRE(map.pos + sizeof(CheckpointHeader) == good.size());  // the map lines up with the real layout
  int named = 0, flags = 0;
  for (const FieldMap::Field& f : map.fields) {
    for (long double v : {f.lo - 1, f.hi + 1}) {
      if (v < type_min(f.size, f.is_signed) || v > type_max(f.size, f.is_signed)) continue;
      std::vector<unsigned char> bad = good;
      put(bad.data() + sizeof(CheckpointHeader) + f.at, f.size, v, f.is_signed);
      reseal(bad);
      const int st = drillcpp_obs_load(o, bad.data(), bad.size());
      const std::string msg = drillcpp_obs_errmsg(o);
      if (st != DRILLCPP_ERR_INVALID || msg.find(f.name) == std::string::npos) {
        std::fprintf(stderr, "%s = %.0Lf: status %d, message '%s'\n", f.name.c_str(), v, st, msg.c_str());
        REQUIRE(false);
      }
      f.name == "flag" ? ++flags : ++named;
    }
  }
  REQUIRE(named >= 12 && flags >= 14);  // 14 bools, 9 scalars, 1 + 256 phases, two bounds each
  std::printf("%d counts and indices and %d flags out of range, resealed: each refused, naming it\n", named, flags);

  // 3. flips with the checksum recomputed: refused or accepted, never a crash.
  long accepted = 0, refused = 0;
  std::vector<double> tail(50 * DRILLCPP_EST_COLUMNS);
  for (std::size_t at = sizeof(CheckpointHeader); at < good.size(); at += 7) {
    std::vector<unsigned char> bad = good;
    bad[at] ^= static_cast<unsigned char>(1u << (at % 8));
    reseal(bad);
    const int st = drillcpp_obs_load(o, bad.data(), bad.size());
    if (st != DRILLCPP_OK) {
      REQUIRE(st == DRILLCPP_ERR_INVALID);
      ++refused;
      continue;
    }
    ++accepted;
    const int rs = drillcpp_obs_run(o, 50, &meas[half * DRILLCPP_MEAS_COLUMNS], DRILLCPP_MEAS_COLUMNS, tail.data(),
                                    DRILLCPP_EST_COLUMNS);
    REQUIRE(rs == DRILLCPP_OK || rs == DRILLCPP_ERR_NUMERIC || rs == DRILLCPP_ERR_INVALID);
    if (rs != DRILLCPP_OK) REQUIRE(drillcpp_obs_reset(o) == DRILLCPP_OK);
  }
  std::printf("resealed flips: %ld accepted (a state of other values, which then ran), %ld refused\n", accepted,
              refused);

  // Format 1 (drillcpp 1.5 and older) and 2 (1.6.0 to 1.7.0) are refused,
  // naming theirs and this library's, and what to do.
  REQUIRE(good[offsetof(CheckpointHeader, format)] == 4);
  for (const std::uint32_t format : {1u, 2u, 3u}) {
    std::vector<unsigned char> old = good;
    std::memcpy(old.data() + offsetof(CheckpointHeader, format), &format, 4);
    REQUIRE(drillcpp_obs_load(o, old.data(), old.size()) == DRILLCPP_ERR_INVALID);
    const std::string msg = drillcpp_obs_errmsg(o);
    REQUIRE(msg.find("checkpoint format " + std::to_string(format)) != std::string::npos);
    REQUIRE(msg.find("reads format 4") != std::string::npos && msg.find("start the observer afresh") != std::string::npos);
  }

  drillcpp_obs_destroy(o);
  drillcpp_obs_destroy(ref);
  drillcpp_sim_destroy(s);
  drillcpp_case_destroy(c);
  return 0;
}
