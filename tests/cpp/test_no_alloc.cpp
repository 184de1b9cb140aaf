// Proves that step, run, profile, info, save and load calls allocate nothing. Every
// allocation is counted while `armed` is set:
// - normally by interposing malloc and friends (the executable's definitions
//   win over libc's for the shared library too);
// - under AddressSanitizer, whose allocator replaces malloc, by ASan's own
//   allocation hook (it sees malloc, calloc, realloc, posix_memalign and new).
#include <malloc.h>

#include <atomic>
#include <vector>

#include "common_case.hpp"
#include "rig_rows.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define DRILLCPP_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DRILLCPP_ASAN 1
#endif
#endif

static std::atomic<bool> armed{false};
static std::atomic<long> count{0};

#ifdef DRILLCPP_ASAN
#if __has_include(<sanitizer/allocator_interface.h>)
#include <sanitizer/allocator_interface.h>
#else  // GCC ships no such header, but its libasan (compiler-rt) has the call
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                                         void (*free_hook)(const volatile void*));
#endif

static void on_malloc(const volatile void*, size_t) {
  if (armed) ++count;
}
static void on_free(const volatile void*) {}
static const bool hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free) != 0;
#else
static const bool hooks_installed = true;

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);

extern "C" void* malloc(size_t n) {
  if (armed) ++count;
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  if (armed) ++count;
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  if (armed) ++count;
  return __libc_realloc(p, n);
}
extern "C" int posix_memalign(void** p, size_t a, size_t n) {
  if (armed) ++count;
  *p = __libc_memalign(a, n);
  return *p ? 0 : 12;
}
#endif

int main() {
  REQUIRE(hooks_installed);
  // Self-check: the counter sees an allocation made through the library's route.
  armed = true;
  std::vector<double>* probe = new std::vector<double>(10);
  armed = false;
  REQUIRE(count > 0);
  delete probe;
  count = 0;

  drillcpp_case* c = make_test_case();
  drillcpp_sim* s = nullptr;
  REQUIRE(drillcpp_sim_create(c, &s) == DRILLCPP_OK);
  size_t n = 0;
  REQUIRE(drillcpp_sim_nodes(s, &n) == DRILLCPP_OK);
  std::vector<double> prof(n), out(2000 * DRILLCPP_SIM_COLUMNS), row(DRILLCPP_SIM_COLUMNS);
  std::vector<double> in(500 * DRILLCPP_SIM_INPUTS, 1.0);
  double v;
  armed = true;
  REQUIRE(drillcpp_sim_run(s, 2000, nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);  // off bottom, tag, WOB ramp
  for (int i = 0; i < 10; ++i) REQUIRE(drillcpp_sim_step(s, row.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
  REQUIRE(drillcpp_sim_run(s, 500, in.data(), DRILLCPP_SIM_INPUTS, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
  for (int p = DRILLCPP_PROF_X; p <= DRILLCPP_PROF_MD; ++p) REQUIRE(drillcpp_sim_profile(s, p, prof.data(), n) == DRILLCPP_OK);
  REQUIRE(drillcpp_sim_info(s, DRILLCPP_INFO_BREAKOFF_TORQUE, &v) == DRILLCPP_OK);
  REQUIRE(drillcpp_sim_reset(s) == DRILLCPP_OK);
  REQUIRE(drillcpp_sim_run(s, 100, nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
  armed = false;
  std::printf("allocations during step/run/profile/info/reset: %ld\n", count.load());
  REQUIRE(count == 0);

  // The stick-slip mitigation controllers: plain PI, then engaged (at 5 s), and after a reset.
  for (int mode : {3, 4}) {  // impedance, softtorque
    drillcpp_case* cm = make_test_case();
    REQUIRE(drillcpp_case_set(cm, DRILLCPP_P_TD_MODE, mode) == DRILLCPP_OK);
    REQUIRE(drillcpp_case_set(cm, DRILLCPP_P_TD_ENGAGE, 5.0) == DRILLCPP_OK);
    drillcpp_sim* sm = nullptr;
    REQUIRE(drillcpp_sim_create(cm, &sm) == DRILLCPP_OK);
    count = 0;
    armed = true;
    REQUIRE(drillcpp_sim_run(sm, 2000, nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
    REQUIRE(drillcpp_sim_info(sm, DRILLCPP_INFO_TD_IMPEDANCE, &v) == DRILLCPP_OK);
    REQUIRE(drillcpp_sim_reset(sm) == DRILLCPP_OK);
    REQUIRE(drillcpp_sim_run(sm, 500, in.data(), DRILLCPP_SIM_INPUTS, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
    armed = false;
    std::printf("allocations during step/run/reset, top-drive mode %d: %ld\n", mode, count.load());
    REQUIRE(count == 0);
    drillcpp_sim_destroy(sm);
    drillcpp_case_destroy(cm);
  }
  count = 0;

  // The observer's per-sample and batch calls, on and off bottom, with a dropout.
  drillcpp_obs* o = nullptr;
  REQUIRE(drillcpp_obs_create(c, &o) == DRILLCPP_OK);
  REQUIRE(drillcpp_sim_reset(s) == DRILLCPP_OK);
  REQUIRE(drillcpp_sim_run(s, 2000, nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
  std::vector<double> meas(2000 * DRILLCPP_MEAS_COLUMNS), est(2000 * DRILLCPP_EST_COLUMNS);
  for (int i = 0; i < 2000; ++i) {
    const double* r = &out[i * DRILLCPP_SIM_COLUMNS];
    double* m = &meas[i * DRILLCPP_MEAS_COLUMNS];
    m[DRILLCPP_MEAS_TIME] = r[DRILLCPP_COL_TIME];
    m[DRILLCPP_MEAS_OMEGA_TD] = (i > 900 && i < 950) ? NAN : r[DRILLCPP_COL_OMEGA_TD];
    m[DRILLCPP_MEAS_TORQUE] = r[DRILLCPP_COL_TAU_MOTOR];
    m[DRILLCPP_MEAS_ROP] = r[DRILLCPP_COL_ROP];
    m[DRILLCPP_MEAS_BIT_DEPTH] = r[DRILLCPP_COL_BIT_DEPTH];
    m[DRILLCPP_MEAS_HOLE_DEPTH] = r[DRILLCPP_COL_HOLE_DEPTH];
    m[DRILLCPP_MEAS_WOB] = r[DRILLCPP_COL_WOB];
    m[DRILLCPP_MEAS_ON_BOTTOM] = NAN;
  }
  size_t on = 0, phases = 0;
  REQUIRE(drillcpp_obs_nodes(o, &on) == DRILLCPP_OK);
  std::vector<double> oprof(on);
  double pt;
  int ph;
  armed = true;
  REQUIRE(drillcpp_obs_run(o, 1000, meas.data(), DRILLCPP_MEAS_COLUMNS, est.data(), DRILLCPP_EST_COLUMNS) == DRILLCPP_OK);
  for (int i = 1000; i < 2000; ++i) {  // a live feed: update, then prepare (mostly) before the next sample
    REQUIRE(drillcpp_obs_update(o, &meas[i * DRILLCPP_MEAS_COLUMNS], DRILLCPP_MEAS_COLUMNS, &est[i * DRILLCPP_EST_COLUMNS], DRILLCPP_EST_COLUMNS) == DRILLCPP_OK);
    if (i % 5) REQUIRE(drillcpp_obs_prepare(o) == DRILLCPP_OK);
  }
  REQUIRE(drillcpp_obs_profile(o, DRILLCPP_PROF_OMEGA, oprof.data(), on) == DRILLCPP_OK);
  REQUIRE(drillcpp_obs_phase_count(o, &phases) == DRILLCPP_OK);
  REQUIRE(drillcpp_obs_phase_change(o, phases - 1, &pt, &ph) == DRILLCPP_OK);
  armed = false;
  // A checkpoint saved, then loaded back in the middle of the run (the
  // buffer is the caller's, sized by a query beforehand).
  size_t ck_size = 0, ck_written = 0;
  REQUIRE(drillcpp_obs_save(o, nullptr, 0, &ck_size) == DRILLCPP_OK);
  std::vector<unsigned char> ck(ck_size);
  armed = true;
  REQUIRE(drillcpp_obs_save(o, ck.data(), ck.size(), &ck_written) == DRILLCPP_OK);
  const long before_load = count.load();
  REQUIRE(drillcpp_obs_load(o, ck.data(), ck.size()) == DRILLCPP_OK);
  std::printf("allocations during one checkpoint load: %ld\n", count.load() - before_load);
  REQUIRE(drillcpp_obs_freeze(o, DRILLCPP_GROUP_BIT, 1) == DRILLCPP_OK);
  REQUIRE(drillcpp_obs_reset(o) == DRILLCPP_OK);
  armed = false;
  std::printf("allocations during observer update/prepare/run/profile/save/load/reset: %ld\n", count.load());
  REQUIRE(count == 0);
  // The operating-point fit: samples and the result (created before arming).
  drillcpp_opfit* op = nullptr;
  REQUIRE(drillcpp_opfit_create(&op) == DRILLCPP_OK);
  std::vector<double> oprows(600 * DRILLCPP_OP_IN_COLUMNS);
  for (int i = 0; i < 600; ++i) {
    double* r = &oprows[i * DRILLCPP_OP_IN_COLUMNS];
    const double v = (i < 300 ? 20.0 : 40.0) / 3600.0;
    r[DRILLCPP_OP_IN_TIME] = i, r[DRILLCPP_OP_IN_ROP] = v, r[DRILLCPP_OP_IN_OMEGA] = 6.8;
    r[DRILLCPP_OP_IN_TAU_BIT] = 4.6e3 + 2.2e6 * v / 6.8 + (i % 7) * 10.0, r[DRILLCPP_OP_IN_ON_BOTTOM] = 1;
    r[DRILLCPP_OP_IN_DEPTH] = 1000 + 0.01 * i, r[DRILLCPP_OP_IN_WOB] = 1e5;
  }
  double opres[DRILLCPP_OP_OUT_COLUMNS], oppt[DRILLCPP_OP_PT_COLUMNS];
  armed = true;
  REQUIRE(drillcpp_opfit_run(op, 600, oprows.data(), DRILLCPP_OP_IN_COLUMNS) == DRILLCPP_OK);
  REQUIRE(drillcpp_opfit_result(op, opres, DRILLCPP_OP_OUT_COLUMNS) == DRILLCPP_OK);
  REQUIRE(drillcpp_opfit_point(op, 0, oppt, DRILLCPP_OP_PT_COLUMNS) == DRILLCPP_OK);
  REQUIRE(drillcpp_opfit_reset(op) == DRILLCPP_OK);
  armed = false;
  std::printf("allocations during the operating-point fit: %ld\n", count.load());
  REQUIRE(opres[DRILLCPP_OP_OUT_STATUS] == DRILLCPP_OP_OK && opres[DRILLCPP_OP_OUT_LEVELS] == 2);
  drillcpp_opfit_destroy(op);
  REQUIRE(count == 0);
  REQUIRE(est[1999 * DRILLCPP_EST_COLUMNS + DRILLCPP_EST_ON_BOTTOM] == 1.0);  // the on-bottom path ran
  REQUIRE(phases >= 3);
  drillcpp_obs_destroy(o);
  REQUIRE(out[99 * DRILLCPP_SIM_COLUMNS + DRILLCPP_COL_OMEGA_TD] > 0);

  // The coupled axial-torsional model (MODEL.md §12): depth-of-cut bit, prescribed
  // block velocity then the autodriller, tagging bottom and drilling.
  for (int top = 0; top <= 1; ++top) {
    drillcpp_case* ca = make_test_case();
    const int ids[] = {DRILLCPP_P_AXIAL_ENABLED, DRILLCPP_P_AXIAL_DAMPING, DRILLCPP_P_AXIAL_TOP, DRILLCPP_P_BIT_MODEL,
                       DRILLCPP_P_BIT_RADIUS, DRILLCPP_P_BIT_EPS, DRILLCPP_P_BIT_MU_GAMMA, DRILLCPP_P_BIT_WEAR_FLAT,
                       DRILLCPP_P_BIT_SIGMA};
    const double vals[] = {1, 1.0, static_cast<double>(top), 1, 0.108, 60e6, 0.6, 0.011, 60e6};
    for (int k = 0; k < 9; ++k) REQUIRE(drillcpp_case_set(ca, ids[k], vals[k]) == DRILLCPP_OK);
    double tw[] = {0, 5}, wsp[] = {0, 100e3};
    REQUIRE(drillcpp_case_set_schedule(ca, DRILLCPP_S_WOB_SETPOINT, 2, tw, wsp) == DRILLCPP_OK);
    drillcpp_sim* sa = nullptr;
    REQUIRE(drillcpp_sim_create(ca, &sa) == DRILLCPP_OK);
    count = 0;
    armed = true;
    REQUIRE(drillcpp_sim_run(sa, 2000, nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
    for (int i = 0; i < 10; ++i) REQUIRE(drillcpp_sim_step(sa, row.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
    REQUIRE(drillcpp_sim_run(sa, 500, in.data(), DRILLCPP_SIM_INPUTS, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
    REQUIRE(drillcpp_sim_info(sa, DRILLCPP_INFO_AXIAL_ENERGY, &v) == DRILLCPP_OK);
    REQUIRE(drillcpp_sim_reset(sa) == DRILLCPP_OK);
    REQUIRE(drillcpp_sim_run(sa, 1500, nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
    armed = false;
    std::printf("allocations during the axial simulator (top %d): %ld\n", top, count.load());
    REQUIRE(count == 0);
    REQUIRE(out[1499 * DRILLCPP_SIM_COLUMNS + DRILLCPP_COL_BIT_CONTACT] == 1.0);  // the contact path ran
    drillcpp_sim_destroy(sa);
    drillcpp_case_destroy(ca);
  }
  // The rig-state detector (ABI 1.7): run, update, set, reset, a NaN row.
  {
    RigLog g = scripted_rig_log();
    drillcpp_rig* r = nullptr;
    REQUIRE(drillcpp_rig_create(&r) == DRILLCPP_OK);
    std::vector<double> ro(g.n() * DRILLCPP_RIG_OUTPUTS);
    double nanrow[DRILLCPP_RIG_INPUTS];
    for (double& x : nanrow) x = NAN;
    count = 0;
    armed = true;
    REQUIRE(drillcpp_rig_run(r, g.n(), g.rows.data(), DRILLCPP_RIG_INPUTS, ro.data(), DRILLCPP_RIG_OUTPUTS) == DRILLCPP_OK);
    REQUIRE(drillcpp_rig_reset(r) == DRILLCPP_OK);
    REQUIRE(drillcpp_rig_set(r, DRILLCPP_RIG_P_BLOCK_WEIGHT, 300e3) == DRILLCPP_OK);
    for (size_t i = 0; i < g.n(); ++i)
      REQUIRE(drillcpp_rig_update(r, &g.rows[i * DRILLCPP_RIG_INPUTS], DRILLCPP_RIG_INPUTS, &ro[i * DRILLCPP_RIG_OUTPUTS],
                                  DRILLCPP_RIG_OUTPUTS) == DRILLCPP_OK);
    REQUIRE(drillcpp_rig_update(r, nanrow, DRILLCPP_RIG_INPUTS, ro.data(), DRILLCPP_RIG_OUTPUTS) == DRILLCPP_OK);
    armed = false;
    std::printf("allocations during rig run/update/set/reset: %ld\n", count.load());
    REQUIRE(count == 0);
    REQUIRE(ro[(g.n() - 1) * DRILLCPP_RIG_OUTPUTS + DRILLCPP_RIG_OUT_STATE] == DRILLCPP_RIG_STATE_TRIPPING_OUT);
    drillcpp_rig_destroy(r);
  }
  drillcpp_sim_destroy(s);
  drillcpp_case_destroy(c);
  return 0;
}
