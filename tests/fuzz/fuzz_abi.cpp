// libFuzzer harness for the C ABI (include/drillcpp.h): the input bytes are a
// program of ABI calls on one case, one simulator and one observer handle.
//
// Checked on every call (a violation aborts, which libFuzzer records):
// - every status is one of the documented codes;
// - a non-OK status on a non-NULL handle comes with a non-empty message;
// - a failing *_create leaves *out NULL and a message in the case;
// - the columns of an OK row that the header promises finite are finite,
//   caller columns beyond the library's are NaN;
// - buffers are sized exactly to what a call may touch (ASan catches overruns).
// The work per input is bounded (cells, internal steps, rows), so that the
// fuzzer runs thousands of inputs per second.
//
// Built two ways: with clang -fsanitize=fuzzer (make fuzz), and with the
// normal compiler plus tests/fuzz/replay_main.cpp, which runs every file of
// the corpus and crash directories through LLVMFuzzerTestOneInput (make test).
#include <drillcpp.h>
#include "fuzz_contract.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

namespace {

// Harness limits: bounded work per input.
constexpr double kMaxCells = 2000;        // refuse to create above this (estimated total cells)
constexpr double kMaxWork = 4e5;          // node-steps per input (sim and observer together)
constexpr size_t kMaxRows = 64;           // rows per batch call
constexpr size_t kMaxCols = 24;           // caller columns (library: 13, 3, 8, 16)
constexpr size_t kMaxSurvey = 12;         // survey stations / schedule points
constexpr size_t kMaxSections = 6;
constexpr double kMaxSsiSamples = 1e5;    // SSI window in samples (it allocates that many)

[[noreturn]] void violation(const char* what, int status, const char* msg) {
  fuzz::violation("fuzz_abi", what, status, msg);
}

// Checks a status and the message that must come with a failure.
int check(int st, const char* msg, const char* what) {
  if (msg == nullptr) violation("errmsg returned NULL", st, msg);
  return fuzz::check_status("fuzz_abi", st, msg, what);
}

class Input {
 public:
  Input(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  bool empty() const { return i_ >= n_; }
  uint8_t u8() { return i_ < n_ ? d_[i_++] : 0; }
  uint16_t u16() { return static_cast<uint16_t>(u8() | (u8() << 8)); }
  uint64_t u64() {
    uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<uint64_t>(u8()) << (8 * k);
    return v;
  }
  // A double: a special value, a scaled "plausible" number, or raw bits.
  double num() {
    static const double special[] = {NAN, INFINITY, -INFINITY, 0.0, -0.0, 1.0, -1.0, 1e300, -1e300, 1e-300,
                                     DBL_MIN / 4, DBL_MAX, 0.5, 2.0, 1e6, 1e12};
    const uint8_t k = u8();
    if (k < 32) return special[k % 16];
    if (k < 224) {
      const double mant = u16() / 65535.0 * 10.0;
      const int e = static_cast<int>(u8() % 24) - 12;
      const double v = mant * std::pow(10.0, e);
      return (k & 1) ? -v : v;
    }
    if (k < 240) return static_cast<double>(static_cast<int>(u8()) - 16);
    double v;
    const uint64_t bits = u64();
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  // A column count: never huge (the caller's buffer is that wide).
  size_t cols() { return u8() % (kMaxCols + 1); }
  // A size: mostly small, sometimes at a boundary.
  size_t count(size_t cap) {
    const uint8_t k = u8();
    if (k == 255) return SIZE_MAX;
    if (k == 254) return SIZE_MAX / 8 + 1;
    return k % (cap + 1);
  }

 private:
  const uint8_t* d_;
  size_t n_;
  size_t i_ = 0;
};

// Estimated grid of a case (a copy of make_grid's sizing), to refuse creating
// handles whose work would slow the fuzzer down. Values are read back from
// the case, so this sees what the library stored.
struct GridEstimate {
  bool too_big = false;  // valid, but more cells than the harness allows
  double cells = 0, dt = 0, travel = 0;
};

// Invalid values are not "too big": the library refuses them before it builds
// anything, which is cheap and worth exercising.
GridEstimate estimate_grid(const drillcpp_case* c, bool observer) {
  GridEstimate g;
  size_t ns = 0;
  if (drillcpp_case_section_count(c, &ns) != DRILLCPP_OK || ns == 0) return g;
  double L = 0, travel = 0, min_travel = INFINITY;
  for (size_t i = 0; i < ns; ++i) {
    double len = 0, G = 0, rho = 0;
    drillcpp_case_get_section(c, i, DRILLCPP_SEC_LENGTH, &len);
    drillcpp_case_get_section(c, i, DRILLCPP_SEC_SHEAR_MODULUS, &G);
    drillcpp_case_get_section(c, i, DRILLCPP_SEC_DENSITY, &rho);
    if (!(len > 0 && G > 0 && rho > 0)) return g;
    const double tt = len / std::sqrt(G / rho);
    L += len;
    travel += tt;
    min_travel = std::min(min_travel, tt);
  }
  double cells = 0, cell_size = 0, sample = 0, obs_cells = 0;
  drillcpp_case_get(c, DRILLCPP_P_CELLS, &cells);
  drillcpp_case_get(c, DRILLCPP_P_CELL_SIZE, &cell_size);
  drillcpp_case_get(c, DRILLCPP_P_SAMPLE, &sample);
  drillcpp_case_get(c, DRILLCPP_P_OBS_CELLS, &obs_cells);
  if (observer && obs_cells > 0) {
    cells = obs_cells;
    cell_size = 0;
  }
  const double n_target = cell_size > 0 ? std::max(1.0, std::round(L / cell_size)) : cells;
  if (!(n_target >= 1) || !(sample > 0) || !std::isfinite(sample)) return g;
  if (n_target > kMaxCells) {
    g.too_big = true;
    return g;
  }
  const double dt0 = std::min(travel / n_target, min_travel);
  const double m = std::ceil(sample / dt0 * (1 - 1e-12));
  if (!(m >= 1) || m > 1e7) return g;
  g.dt = sample / m;
  g.cells = travel / g.dt + static_cast<double>(ns);
  g.travel = travel;
  g.too_big = !(g.cells <= kMaxCells);
  return g;
}

bool ssi_window_ok(const drillcpp_case* c) {
  double w = 0, sample = 0;
  drillcpp_case_get(c, DRILLCPP_P_SSI_WINDOW, &w);
  drillcpp_case_get(c, DRILLCPP_P_SAMPLE, &sample);
  return !(sample > 0) || !(w > 0) || w / sample <= kMaxSsiSamples;
}

// A complete, valid case (three sections, soft string, drilling) so that the
// fuzzer starts from states that step and observe.
void default_case(drillcpp_case* c, int cells) {
  struct S { double v[DRILLCPP_SEC_COUNT]; };
  const S secs[] = {{{1500, 0.127, 0.1086, 61e9, 7850, 0, 0, 0}},
                    {{150, 0.127, 0.0762, 61e9, 7850, 0.08, 0, 0}},
                    {{100, 0.171, 0.0714, 67e9, 7850, 0, 0, 0}}};
  for (const S& s : secs) {
    size_t i = 0;
    drillcpp_case_add_section(c, "s", &i);
    for (int p = 0; p < DRILLCPP_SEC_COUNT; ++p) drillcpp_case_set_section(c, i, p, s.v[p]);
  }
  const double deg = 3.14159265358979323846 / 180.0;
  double md[] = {0, 300, 900, 1400, 2000};
  double inc[] = {0, 0, 35 * deg, 50 * deg, 50 * deg};
  double azi[] = {0, 0, 20 * deg, 60 * deg, 60 * deg};
  drillcpp_case_set_survey(c, 5, md, inc, azi);
  drillcpp_case_set(c, DRILLCPP_P_NORMAL_FORCE, 1);
  drillcpp_case_set(c, DRILLCPP_P_MUD_DENSITY, 1200);
  drillcpp_case_set(c, DRILLCPP_P_MU_STATIC, 0.35);
  drillcpp_case_set(c, DRILLCPP_P_MU_KINETIC, 0.25);
  drillcpp_case_set(c, DRILLCPP_P_CELLS, cells);
  drillcpp_case_set(c, DRILLCPP_P_SAMPLE, 0.05);
  drillcpp_case_set(c, DRILLCPP_P_BIT_A1, 2.2e6);
  drillcpp_case_set(c, DRILLCPP_P_BIT_A2, 4.6e3);
  drillcpp_case_set(c, DRILLCPP_P_HOLE_DEPTH, 1750.05);
  drillcpp_case_set(c, DRILLCPP_P_SSI_WINDOW, 2.0);
  double t[] = {0, 1}, sp[] = {0, 6.0};
  drillcpp_case_set_schedule(c, DRILLCPP_S_SETPOINT, 2, t, sp);
  double tr[] = {0, 1, 2}, rop[] = {0, 0, 0.01};
  drillcpp_case_set_schedule(c, DRILLCPP_S_ROP, 3, tr, rop);
  double tw[] = {0, 2, 3}, wob[] = {0, 0, 80e3};
  drillcpp_case_set_schedule(c, DRILLCPP_S_WOB, 3, tw, wob);
}

const int kSimFinite[] = {DRILLCPP_COL_TIME, DRILLCPP_COL_OMEGA_TD, DRILLCPP_COL_TAU_MOTOR, DRILLCPP_COL_TAU_TOP,
                          DRILLCPP_COL_OMEGA_BIT, DRILLCPP_COL_TAU_BIT, DRILLCPP_COL_ROP, DRILLCPP_COL_BIT_DEPTH,
                          DRILLCPP_COL_BIT_ANGLE, DRILLCPP_COL_WOB};
const int kEstFinite[] = {DRILLCPP_EST_TIME, DRILLCPP_EST_OMEGA_TD, DRILLCPP_EST_OMEGA_BIT, DRILLCPP_EST_TAU_BIT,
                          DRILLCPP_EST_BIT_ANGLE, DRILLCPP_EST_MU_STATIC, DRILLCPP_EST_MU_KINETIC, DRILLCPP_EST_A1,
                          DRILLCPP_EST_A2, DRILLCPP_EST_ERROR, DRILLCPP_EST_TAU_TOP};

template <size_t N>
void check_rows(const double* out, size_t n, size_t cols, size_t lib_cols, const int (&finite)[N], const char* what) {
  for (size_t i = 0; i < n; ++i) {
    const double* r = out + i * cols;
    for (int k : finite)
      if (static_cast<size_t>(k) < cols && !std::isfinite(r[k])) violation(what, 0, "an OK row has a non-finite value");
    for (size_t k = lib_cols; k < cols; ++k)
      if (!std::isnan(r[k])) violation(what, 0, "a caller column beyond the library's is not NaN");
  }
}

// NaN rows after ERR_NUMERIC (the batch rule: the failing and later rows).
void check_nan_tail(const double* out, size_t n, size_t cols, const char* what) {
  if (n == 0) return;
  const double* last = out + (n - 1) * cols;
  for (size_t k = 0; k < cols; ++k)
    if (!std::isnan(last[k])) violation(what, DRILLCPP_ERR_NUMERIC, "the last row after ERR_NUMERIC is not NaN");
}

// -DFUZZ_STATS: counts of OK calls, printed at exit (to see what a corpus reaches).
#ifdef FUZZ_STATS
struct Stats {
  long sim_ok = 0, sim_rows = 0, obs_ok = 0, obs_rows = 0, numeric = 0, sims = 0, obss = 0;
  ~Stats() {
    std::fprintf(stderr, "stats: sims %ld, sim OK calls %ld (%ld rows), observers %ld, obs OK calls %ld (%ld rows), "
                 "ERR_NUMERIC %ld\n", sims, sim_ok, sim_rows, obss, obs_ok, obs_rows, numeric);
  }
} stats;
#define STAT(x) (stats.x)
#else
long stat_sink;
#define STAT(x) stat_sink
#endif

struct Harness {
  drillcpp_case* c = nullptr;
  drillcpp_sim* s = nullptr;
  drillcpp_obs* o = nullptr;
  double work = 0;
  double sim_cost = 0;  // node-steps per sample
  double obs_nodes = 0, obs_dt = 0, obs_travel = 0, obs_t = 0;
  bool obs_started = false;
  std::vector<double> a, b;

  ~Harness() {
    drillcpp_sim_destroy(s);
    drillcpp_obs_destroy(o);
    drillcpp_case_destroy(c);
  }

  int cs(int st, const char* what) { return check(st, drillcpp_case_errmsg(c), what); }
  int ss(int st, const char* what) { return check(st, drillcpp_sim_errmsg(s), what); }
  int os(int st, const char* what) { return check(st, drillcpp_obs_errmsg(o), what); }

  void new_case(Input& in) {
    drillcpp_case_destroy(c);
    c = nullptr;
    const int st = drillcpp_case_create(&c);
    if (!fuzz::known_status(st) || (st == DRILLCPP_OK) != (c != nullptr)) violation("case_create", st, "");
    if (st == DRILLCPP_OK && (in.u8() & 1)) default_case(c, 20 + in.u8() % 100);
  }

  void create_sim() {
    drillcpp_sim_destroy(s);
    s = nullptr;
    const GridEstimate g = estimate_grid(c, false);
    if (g.too_big || !ssi_window_ok(c)) return;
    drillcpp_sim* out = reinterpret_cast<drillcpp_sim*>(1);
    const int st = cs(drillcpp_sim_create(c, &out), "sim_create");
    if (st != DRILLCPP_OK) {
      if (out != nullptr) violation("sim_create failed but *out is not NULL", st, drillcpp_case_errmsg(c));
      return;
    }
    if (out == nullptr) violation("sim_create OK but *out is NULL", st, "");
    ++STAT(sims);
    s = out;
    double nodes = 0, sps = 0;
    ss(drillcpp_sim_info(s, DRILLCPP_INFO_NODES, &nodes), "sim_info");
    ss(drillcpp_sim_info(s, DRILLCPP_INFO_STEPS_PER_SAMPLE, &sps), "sim_info");
    sim_cost = nodes * sps;
    if (!(nodes >= 2) || !(sps >= 1)) violation("sim_info: nodes or steps_per_sample", 0, "");
    const char* w = drillcpp_sim_warnings(s);
    if (w == nullptr) violation("sim_warnings returned NULL", 0, "");
    work += nodes;  // the construction
  }

  void create_obs() {
    drillcpp_obs_destroy(o);
    o = nullptr;
    const GridEstimate g = estimate_grid(c, true);
    double gap = 0;
    drillcpp_case_get(c, DRILLCPP_P_OBS_DROPOUT_GAP, &gap);
    if (g.too_big) return;
    drillcpp_obs* out = reinterpret_cast<drillcpp_obs*>(1);
    const int st = cs(drillcpp_obs_create(c, &out), "obs_create");
    if (st != DRILLCPP_OK) {
      if (out != nullptr) violation("obs_create failed but *out is not NULL", st, drillcpp_case_errmsg(c));
      return;
    }
    if (out == nullptr) violation("obs_create OK but *out is NULL", st, "");
    ++STAT(obss);
    o = out;
    size_t n = 0;
    os(drillcpp_obs_nodes(o, &n), "obs_nodes");
    obs_nodes = static_cast<double>(n);
    obs_dt = g.dt;
    obs_travel = g.travel;
    obs_started = false;
    // The dropout gap bounds the steps of one update (see obs_update).
    obs_gap = std::isfinite(gap) ? gap : 0.5;
    if (drillcpp_obs_warnings(o) == nullptr) violation("obs_warnings returned NULL", 0, "");
    work += obs_nodes;
  }
  double obs_gap = 0.5;

  void sim_run(Input& in, bool batch) {
    if (!s) return;
    size_t n = batch ? in.count(kMaxRows) : 1;
    const size_t out_cols = in.cols();
    const uint8_t mode = in.u8();
    const bool with_in = batch && (mode & 1);
    const size_t in_cols = with_in ? in.cols() : static_cast<size_t>(in.u8() % 4);
    const bool null_out = (mode & 0x30) == 0x30;
    const bool huge = n > kMaxRows;
    if (huge) {
      // A huge n is passed only where the library must refuse it before
      // touching memory (the caller would otherwise lie about its buffer).
      const bool refused = null_out || out_cols == 0 || (with_in && in_cols == 0) || n > SIZE_MAX / out_cols ||
                           (with_in && n > SIZE_MAX / in_cols);
      if (!refused) return;
    } else if (sim_cost * static_cast<double>(n) + work > kMaxWork) {
      return;  // over the work budget of this input
    }
    const size_t rows = huge ? 1 : n;
    a.assign(with_in ? rows * in_cols : 0, 0.0);
    for (double& v : a) {
      const uint8_t k = in.u8();
      v = (k < 200) ? (k % 3 == 0 ? k * 0.1 : k % 3 == 1 ? k * 1e-4 : k * 1e3) : in.num();
    }
    b.assign(rows * out_cols, -12345.0);
    static double dummy[1];
    const double* ip = with_in ? (a.empty() ? dummy : a.data()) : nullptr;
    double* op = null_out ? nullptr : (b.empty() ? dummy : b.data());
    const int st = batch ? ss(drillcpp_sim_run(s, n, ip, in_cols, op, out_cols), "sim_run")
                         : ss(drillcpp_sim_step(s, op, out_cols), "sim_step");
    if (huge && st == DRILLCPP_OK) violation("sim_run: a huge n was accepted", st, "");
    if (huge) return;
    if (st == DRILLCPP_OK && n > 0) {
      ++STAT(sim_ok);
      STAT(sim_rows) += static_cast<long>(rows);
      check_rows(op, rows, out_cols, DRILLCPP_SIM_COLUMNS, kSimFinite, "sim_run");
      work += sim_cost * static_cast<double>(rows);
    } else if (st == DRILLCPP_ERR_NUMERIC) {
      ++STAT(numeric);
      check_nan_tail(op, rows, out_cols, "sim_run");
      work += sim_cost * static_cast<double>(rows);
    }
  }

  // Observer times: forward by a small step mostly, sometimes anything.
  double next_time(Input& in) {
    const uint8_t k = in.u8();
    if (k < 160) return obs_t + (k % 16 + 1) * 0.01;
    if (k < 176) return obs_t;                           // repeated
    if (k < 192) return obs_t - (k % 16 + 1) * 0.01;     // backwards
    if (k < 208) return obs_t + (k % 16) * 0.3;          // gaps around the dropout gap
    if (k < 216) return obs_t + 5000.0;                  // beyond max_gap
    return in.num();
  }

  void obs_run(Input& in, bool batch) {
    if (!o) return;
    const size_t n = batch ? in.count(kMaxRows) : 1;
    const size_t meas_cols = in.cols();
    const size_t est_cols = in.cols();
    const uint8_t mode = in.u8();
    const bool null_meas = (mode & 3) == 3, null_est = (mode & 12) == 12;
    const bool huge = n > kMaxRows;
    if (huge) {
      const bool refused = null_meas || null_est || meas_cols < 3 || est_cols == 0 || n > SIZE_MAX / meas_cols ||
                           n > SIZE_MAX / est_cols;
      if (!refused) return;
    }
    const size_t rows = huge ? 1 : n;
    a.assign(rows * meas_cols, NAN);
    std::vector<double> times(rows, NAN);
    double t = obs_t;
    for (size_t i = 0; i < rows; ++i) {
      const double saved = obs_t;
      obs_t = t;
      t = next_time(in);
      obs_t = std::isfinite(saved) ? saved : 0;
      times[i] = t;
      double* m = a.data() + i * meas_cols;
      for (size_t k = 0; k < meas_cols; ++k) {
        if (k == DRILLCPP_MEAS_TIME) {
          m[k] = t;
          continue;
        }
        const uint8_t v = in.u8();
        m[k] = v < 64 ? (k == 1 ? 6.0 : k == 2 ? 2e4 : k == 3 ? 0.01 : k == 7 ? (v & 1) : 1750.0)
                      : v < 200 ? (v - 100) * (k == 2 ? 1e3 : 0.1) : in.num();
      }
      if (!std::isfinite(t)) t = obs_t;
    }
    // Work bound: the internal steps the times of this batch ask for. A gap
    // beyond the dropout gap runs at most four travel times open loop.
    double steps = 0, prev = obs_started ? obs_t : NAN;
    for (size_t i = 0; i < rows && meas_cols > 0; ++i) {
      const double ti = times[i];
      if (std::isfinite(ti) && std::isfinite(prev) && ti > prev) {
        const double dtm = ti - prev;
        const double cap = 4.0 * obs_travel / obs_dt + 2;
        steps += (dtm > obs_gap ? std::min(cap, dtm / obs_dt) + cap : dtm / obs_dt) + 2;
      }
      if (std::isfinite(ti)) prev = ti;
    }
    if (!huge && !(steps * obs_nodes + work <= kMaxWork)) return;
    b.assign(rows * est_cols, -12345.0);
    static double dummy[1];
    const double* mp = null_meas ? nullptr : (a.empty() ? dummy : a.data());
    double* ep = null_est ? nullptr : (b.empty() ? dummy : b.data());
    const int st = batch ? os(drillcpp_obs_run(o, n, mp, meas_cols, ep, est_cols), "obs_run")
                         : os(drillcpp_obs_update(o, mp, meas_cols, ep, est_cols), "obs_update");
    if (huge && st == DRILLCPP_OK) violation("obs_run: a huge n was accepted", st, "");
    if (huge || rows == 0) return;
    if (st == DRILLCPP_OK) {
      ++STAT(obs_ok);
      // A live feed prepares after some updates, not all (no input byte
      // spent: the corpus keeps its meaning).
      if (!batch && (meas_cols & 1)) os(drillcpp_obs_prepare(o), "obs_prepare");
      STAT(obs_rows) += static_cast<long>(rows);
      check_rows(ep, rows, est_cols, DRILLCPP_EST_COLUMNS, kEstFinite, "obs_run");
      for (size_t i = 0; i < rows; ++i) {
        const double e = ep[i * est_cols + DRILLCPP_EST_TIME];
        if (e != times[i]) violation("obs_run: estimate time differs from the measurement's", st, "");
        if (est_cols > DRILLCPP_EST_HEALTH) {
          const double h = ep[i * est_cols + DRILLCPP_EST_HEALTH];
          if (h != DRILLCPP_HEALTH_OK && h != DRILLCPP_HEALTH_DEGRADED && h != DRILLCPP_HEALTH_LOST)
            violation("obs_run: health column", st, "");
        }
        if (est_cols > DRILLCPP_EST_PHASE) {
          const double p = ep[i * est_cols + DRILLCPP_EST_PHASE];
          if (!(p >= DRILLCPP_PHASE_IDLE && p <= DRILLCPP_PHASE_ON_BOTTOM_TUNING)) violation("obs_run: phase", st, "");
        }
      }
      obs_t = times[rows - 1];
      obs_started = true;
      work += steps * obs_nodes;
    } else if (st == DRILLCPP_ERR_NUMERIC) {
      ++STAT(numeric);
      check_nan_tail(ep, rows, est_cols, "obs_run");
      work += steps * obs_nodes;
    }
  }

  void run(Input& in) {
    new_case(in);
    if (!c) return;
    int ops = 0;
    while (!in.empty() && ops++ < 200 && work <= kMaxWork) {
      const uint8_t op = in.u8();
      switch (op % 26) {
        case 0: new_case(in); if (!c) return; break;
        case 1: {
          size_t ns = 0;
          drillcpp_case_section_count(c, &ns);
          if (ns >= kMaxSections) break;
          size_t idx = 12345;
          const uint8_t k = in.u8();
          const char* name = (k & 1) ? nullptr : (k & 2) ? "" : "pipe";
          const int st = cs(drillcpp_case_add_section(c, name, (k & 4) ? nullptr : &idx), "add_section");
          if (st == DRILLCPP_OK && !(k & 4) && idx != ns) violation("add_section index", st, "");
          break;
        }
        case 2: case 3: {
          const size_t i = in.u8() % 8 == 7 ? in.count(255) : in.u8() % 8;
          const int p = static_cast<int>(in.u8()) - 4;  // includes out-of-range ids
          const double v = in.num();
          cs(drillcpp_case_set_section(c, i, p, v), "set_section");
          double back = 0;
          const int st = cs(drillcpp_case_get_section(c, i, p, &back), "get_section");
          (void)st;
          break;
        }
        case 4: case 5: case 6: {
          int p = static_cast<int>(in.u8()) - 8;  // includes out-of-range ids
          if (op & 0x80) p = (op & 0x40) ? INT32_MIN : INT32_MAX;
          double v = in.num();
          // Harness bounds: a fine grid would only slow the fuzzer down.
          if (p == DRILLCPP_P_CELLS && v > kMaxCells && v <= 2e6) v = kMaxCells;
          if (p == DRILLCPP_P_OBS_CELLS && v > kMaxCells && v <= 2e6) v = kMaxCells;
          const int st = cs(drillcpp_case_set(c, p, v), "case_set");
          double back = 0;
          const int gst = cs(drillcpp_case_get(c, p, &back), "case_get");
          if (st == DRILLCPP_OK && gst == DRILLCPP_OK && !(back == v || (std::isnan(back) && std::isnan(v))))
            violation("case_get does not return what case_set stored", st, "");
          break;
        }
        case 7: {
          size_t n = in.count(kMaxSurvey);
          const bool null_arr = (in.u8() & 7) == 7;
          if (n > kMaxSurvey) n = (n == SIZE_MAX && null_arr) ? n : in.u8() % (kMaxSurvey + 1);
          std::vector<double> md(n > kMaxSurvey ? 0 : n), inc(md.size()), azi(md.size());
          double x = 0;
          for (size_t i = 0; i < md.size(); ++i) {
            const uint8_t k = in.u8();
            x = k < 200 ? x + k * 20.0 : in.num();
            md[i] = x;
            inc[i] = in.u8() < 200 ? in.u8() * 0.0125 : in.num();
            azi[i] = in.u8() < 200 ? in.u8() * 0.025 : in.num();
          }
          cs(drillcpp_case_set_survey(c, n, null_arr ? nullptr : md.data(), inc.data(), azi.data()),
             "set_survey");
          break;
        }
        case 8: {
          const int which = static_cast<int>(in.u8() % 7) - 1;
          size_t n = in.u8() % (kMaxSurvey + 1);
          const bool null_arr = (in.u8() & 7) == 7;
          std::vector<double> t(n), v(n);
          double x = 0;
          for (size_t i = 0; i < n; ++i) {
            const uint8_t k = in.u8();
            x = k < 200 ? x + k * 0.05 : in.num();
            t[i] = x;
            const uint8_t kv = in.u8();
            v[i] = kv < 200 ? (which == DRILLCPP_S_ROP ? kv * 1e-4 : which == DRILLCPP_S_WOB ? kv * 1e3 : kv * 0.05)
                            : in.num();
          }
          cs(drillcpp_case_set_schedule(c, which, n, null_arr ? nullptr : t.data(), v.data()), "set_schedule");
          break;
        }
        case 9: create_sim(); break;
        case 10: create_obs(); break;
        case 11: case 12: sim_run(in, false); break;
        case 13: case 14: sim_run(in, true); break;
        case 15: case 16: obs_run(in, false); break;
        case 17: case 18: obs_run(in, true); break;
        case 19: {  // profiles, with a wrong n sometimes
          const bool on_obs = in.u8() & 1;
          const int which = static_cast<int>(in.u8() % 10) - 1;
          size_t nodes = 0;
          if (on_obs ? !o : !s) break;
          if (on_obs) os(drillcpp_obs_nodes(o, &nodes), "obs_nodes");
          else ss(drillcpp_sim_nodes(s, &nodes), "sim_nodes");
          const uint8_t k = in.u8();
          size_t n = k < 200 ? nodes : k < 220 ? nodes + 1 : k < 240 ? (nodes ? nodes - 1 : 0) : 0;
          b.assign(n, -12345.0);
          double* p = (k == 255) ? nullptr : (b.empty() ? nullptr : b.data());
          const int st = on_obs ? os(drillcpp_obs_profile(o, which, p, n), "obs_profile")
                                : ss(drillcpp_sim_profile(s, which, p, n), "sim_profile");
          if (st == DRILLCPP_OK && n != nodes) violation("profile accepted a wrong n", st, "");
          if (st == DRILLCPP_OK)
            for (double v : b)
              if (!std::isfinite(v)) violation("profile value not finite", st, "");
          break;
        }
        case 20: {
          if (!s) break;
          const int which = static_cast<int>(in.u8()) - 2;
          double v = -1;
          const int st = ss(drillcpp_sim_info(s, which, (in.u8() & 15) == 15 ? nullptr : &v), "sim_info");
          if (st == DRILLCPP_OK && which != DRILLCPP_INFO_TWIST && !std::isfinite(v))
            violation("sim_info value not finite", st, "");
          break;
        }
        case 21: {
          if (!o) break;
          const int group = static_cast<int>(in.u8() % 5) - 1;
          os(drillcpp_obs_freeze(o, group, static_cast<int>(in.u8()) - 1), "obs_freeze");
          break;
        }
        case 22: {
          if (!o) break;
          size_t nodes = 0;
          os(drillcpp_obs_nodes(o, &nodes), "obs_nodes");
          const uint8_t k = in.u8();
          size_t n = k < 200 ? nodes : k < 230 ? nodes + 1 : (nodes ? nodes - 1 : 0);
          std::vector<double> om(n), ta(n);
          const uint8_t kind = in.u8();
          for (size_t i = 0; i < n; ++i) {
            om[i] = (kind < 200) ? (kind % 20) * 0.5 : in.num();
            ta[i] = (kind < 200) ? (kind % 7) * 1e3 : in.num();
          }
          const bool null_arr = k == 255;
          os(drillcpp_obs_set_state(o, null_arr ? nullptr : om.data(), ta.data(), n), "obs_set_state");
          break;
        }
        case 23: {
          if (!o) break;
          size_t count = 0;
          os(drillcpp_obs_phase_count(o, &count), "phase_count");
          const uint8_t k = in.u8();
          size_t i = k < 128 ? (count ? count - 1 - (k % count) : 0) : k < 250 ? count + (k % 4) : SIZE_MAX - (k % 3);
          double t = 0;
          int ph = -1;
          const int st = os(drillcpp_obs_phase_change(o, i, &t, &ph), "phase_change");
          if (st == DRILLCPP_OK && (i >= count || ph < DRILLCPP_PHASE_IDLE || ph > DRILLCPP_PHASE_ON_BOTTOM_TUNING))
            violation("phase_change", st, "");
          break;
        }
        case 24: {
          const uint8_t k = in.u8();
          if (k & 1) { if (s) ss(drillcpp_sim_reset(s), "sim_reset"); }
          else if (o) { os(drillcpp_obs_reset(o), "obs_reset"); obs_started = false; obs_t = 0; }
          break;
        }
        case 25: {
          const uint8_t k = in.u8();
          if (k & 1) { drillcpp_sim_destroy(s); s = nullptr; }
          else { drillcpp_obs_destroy(o); o = nullptr; }
          if (k & 2) cs(drillcpp_case_clear_sections(c), "clear_sections");
          break;
        }
      }
    }
  }
};

// The NULL-handle paths once per process (cheap, deterministic).
void null_handles() {
  static bool done = false;
  if (done) return;
  done = true;
  double d = 0;
  size_t n = 0;
  if (drillcpp_case_create(nullptr) != DRILLCPP_ERR_NULL) violation("case_create(NULL)", 0, "");
  if (drillcpp_case_set(nullptr, 0, 1) != DRILLCPP_ERR_NULL) violation("case_set(NULL)", 0, "");
  if (drillcpp_sim_run(nullptr, 1, nullptr, 0, &d, 1) != DRILLCPP_ERR_NULL) violation("sim_run(NULL)", 0, "");
  if (drillcpp_obs_nodes(nullptr, &n) != DRILLCPP_ERR_NULL) violation("obs_nodes(NULL)", 0, "");
  if (drillcpp_obs_prepare(nullptr) != DRILLCPP_ERR_NULL) violation("obs_prepare(NULL)", 0, "");
  if (!drillcpp_case_errmsg(nullptr)[0] || !drillcpp_sim_errmsg(nullptr)[0] || !drillcpp_obs_errmsg(nullptr)[0])
    violation("errmsg(NULL) is empty", 0, "");
  drillcpp_sim* s = reinterpret_cast<drillcpp_sim*>(1);
  if (drillcpp_sim_create(nullptr, &s) != DRILLCPP_ERR_NULL || s != nullptr) violation("sim_create(NULL)", 0, "");
  drillcpp_case_destroy(nullptr);
  drillcpp_sim_destroy(nullptr);
  drillcpp_obs_destroy(nullptr);
  for (int st = -2; st < 10; ++st)
    if (drillcpp_status_string(st) == nullptr) violation("status_string NULL", st, "");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  null_handles();
  Input in(data, size);
  Harness h;
  h.run(in);
  return 0;
}
