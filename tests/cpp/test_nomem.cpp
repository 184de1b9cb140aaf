// No exception crosses the C ABI, even when memory runs out on an error
// path: every entry point that refuses an input builds a message, which
// allocates, so can throw std::bad_alloc. With malloc failing (interposed,
// as in test_no_alloc.cpp) each error path must return a status (the
// error's own, or DRILLCPP_ERR_NOMEM) and never let an exception out, which
// a C caller could not catch (std::terminate, or undefined behaviour).
// Not built under AddressSanitizer (its allocator replaces malloc).
#include <drillcpp.h>
#include <malloc.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "common_case.hpp"

static std::atomic<bool> failing{false};
static std::atomic<long> refused{0};

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);

extern "C" void* malloc(size_t n) {
  if (failing) return ++refused, nullptr;
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  if (failing) return ++refused, nullptr;
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  if (failing) return ++refused, nullptr;
  return __libc_realloc(p, n);
}
extern "C" int posix_memalign(void** p, size_t a, size_t n) {
  if (failing) return ++refused, 12;  // ENOMEM
  *p = __libc_memalign(a, n);
  return *p ? 0 : 12;
}
extern "C" void* aligned_alloc(size_t a, size_t n) {
  if (failing) return ++refused, nullptr;
  return __libc_memalign(a, n);
}
extern "C" void* memalign(size_t a, size_t n) {
  if (failing) return ++refused, nullptr;
  return __libc_memalign(a, n);
}

static int escapes = 0, calls = 0;

// Runs one call with malloc failing; expects a status, any but OK.
template <class F>
static void starved(const char* what, F&& call) {
  ++calls;
  int st = DRILLCPP_OK;
  failing = true;
  try {
    st = call();
  } catch (...) {
    failing = false;
    std::fprintf(stderr, "%s: an exception crossed the C ABI\n", what);
    ++escapes;
    return;
  }
  failing = false;
  if (st == DRILLCPP_OK) {
    std::fprintf(stderr, "%s: returned OK on an error path\n", what);
    ++escapes;
  }
}

int main() {
  drillcpp_case* c = make_test_case(60.0, 200);
  drillcpp_sim* s = nullptr;
  drillcpp_obs* o = nullptr;
  REQUIRE(drillcpp_sim_create(c, &s) == DRILLCPP_OK);
  REQUIRE(drillcpp_obs_create(c, &o) == DRILLCPP_OK);
  size_t n = 0;
  REQUIRE(drillcpp_sim_nodes(s, &n) == DRILLCPP_OK);
  std::vector<double> prof(n + 1), out(4 * DRILLCPP_SIM_COLUMNS), est(4 * DRILLCPP_EST_COLUMNS);
  const double in[6] = {1.0, 0.0, 0.0, NAN, 0.0, 0.0};
  double meas[DRILLCPP_MEAS_COLUMNS] = {0.01, 1.0, 1000.0, NAN, NAN, NAN, NAN, NAN};
  double v = 0, t = 0, a1 = 0, a2 = 0;
  int code = 0;
  char msg[64];
  unsigned char junk[80] = {0};
  starved("sim_run NaN input", [&] { return drillcpp_sim_run(s, 2, in, 3, out.data(), DRILLCPP_SIM_COLUMNS); });
  starved("sim_run out_cols 0", [&] { return drillcpp_sim_run(s, 2, nullptr, 0, out.data(), 0); });
  starved("sim_profile unknown", [&] { return drillcpp_sim_profile(s, 999, prof.data(), n); });
  starved("sim_profile n", [&] { return drillcpp_sim_profile(s, DRILLCPP_PROF_OMEGA, prof.data(), n + 1); });
  starved("sim_info unknown", [&] { return drillcpp_sim_info(s, 999, &v); });
  starved("sim_nodes NULL", [&] { return drillcpp_sim_nodes(s, nullptr); });
  starved("sim_create NULL out", [&] { return drillcpp_sim_create(c, nullptr); });
  starved("obs_update 2 columns", [&] { return drillcpp_obs_update(o, meas, 2, est.data(), DRILLCPP_EST_COLUMNS); });
  starved("obs_run NULL", [&] { return drillcpp_obs_run(o, 1, nullptr, 3, est.data(), DRILLCPP_EST_COLUMNS); });
  starved("obs_info unknown", [&] { return drillcpp_obs_info(o, 999, &v); });
  starved("obs_profile unknown", [&] { return drillcpp_obs_profile(o, 999, prof.data(), n); });
  starved("obs_freeze unknown", [&] { return drillcpp_obs_freeze(o, 99, 1); });
  starved("obs_set_state n", [&] { return drillcpp_obs_set_state(o, prof.data(), prof.data(), n + 1); });
  starved("obs_event index", [&] { return drillcpp_obs_event(o, 1000000, &t, &code); });
  starved("obs_phase_change index", [&] { return drillcpp_obs_phase_change(o, 1000000, &t, &code); });
  starved("obs_load junk", [&] { return drillcpp_obs_load(o, junk, sizeof junk); });
  starved("obs_save short", [&] { size_t w; return drillcpp_obs_save(o, junk, 1, &w); });
  // The string follows the depth (ABI 1.10): the rebuild allocates a whole observer;
  // refused, the observer is as it was (same bit depth).
  double obs_depth = 0, after = 0;
  REQUIRE(drillcpp_obs_info(o, DRILLCPP_OBS_INFO_BIT_DEPTH, &obs_depth) == DRILLCPP_OK);
  starved("obs_set_bit_depth", [&] { return drillcpp_obs_set_bit_depth(o, obs_depth + 10.0); });
  REQUIRE(drillcpp_obs_info(o, DRILLCPP_OBS_INFO_BIT_DEPTH, &after) == DRILLCPP_OK && after == obs_depth);
  starved("obs_split_formation index", [&] { return drillcpp_obs_split_formation(o, 99, prof.data(), 3); });
  starved("obs_split_point_count NULL", [&] { return drillcpp_obs_split_point_count(o, nullptr); });
  starved("obs_split_formation_count NULL", [&] { return drillcpp_obs_split_formation_count(o, nullptr); });
  starved("case_get unknown", [&] { return drillcpp_case_get(c, 99999, &v); });
  starved("case_set range", [&] { return drillcpp_case_set(c, DRILLCPP_P_MU_STATIC, -5.0); });
  starved("case_get_section index", [&] { return drillcpp_case_get_section(c, 999, 0, &v); });
  starved("case_get_survey NULL", [&] { return drillcpp_case_get_survey(c, 0, nullptr, nullptr, nullptr, nullptr); });
  starved("bit_params", [&] { return drillcpp_bit_params(-1, 1, 1, 1, 1, &a1, &a2); });
  starved("bit_params_msg", [&] { return drillcpp_bit_params_msg(-1, 1, 1, 1, 1, &a1, &a2, msg, sizeof msg); });
  // The rig-state detector (ABI 1.7): refusals and creation.
  drillcpp_rig* rig = nullptr;
  REQUIRE(drillcpp_rig_create(&rig) == DRILLCPP_OK);
  double rig_in[2 * DRILLCPP_RIG_INPUTS], rig_out[2 * DRILLCPP_RIG_OUTPUTS];
  for (double& x : rig_in) x = NAN;
  rig_in[DRILLCPP_RIG_IN_TIME] = 5;
  rig_in[DRILLCPP_RIG_INPUTS + DRILLCPP_RIG_IN_TIME] = 4;
  starved("rig_set range", [&] { return drillcpp_rig_set(rig, DRILLCPP_RIG_P_RPM_ON, 60.0); });
  starved("rig_set unknown", [&] { return drillcpp_rig_set(rig, 99, 1.0); });
  starved("rig_get unknown", [&] { return drillcpp_rig_get(rig, 99, &v); });
  starved("rig_get NULL", [&] { return drillcpp_rig_get(rig, 0, nullptr); });
  starved("rig_run backwards", [&] {
    return drillcpp_rig_run(rig, 2, rig_in, DRILLCPP_RIG_INPUTS, rig_out, DRILLCPP_RIG_OUTPUTS);
  });
  starved("rig_run in_cols 0", [&] { return drillcpp_rig_run(rig, 1, rig_in, 0, rig_out, 1); });
  drillcpp_rig* rig2 = nullptr;
  starved("rig_create", [&] { return drillcpp_rig_create(&rig2); });
  drillcpp_rig_destroy(rig2);
  drillcpp_rig_destroy(rig);
  // The string at depth (ABI 1.9): its loads allocate the nodes of that depth.
  drillcpp_string* str = nullptr;
  REQUIRE(drillcpp_string_create(c, &str) == DRILLCPP_OK);
  double loads[DRILLCPP_STR_COLUMNS];
  REQUIRE(drillcpp_string_info(str, DRILLCPP_STR_INFO_CASE_BIT_DEPTH, &v) == DRILLCPP_OK);
  const double depth = v;
  REQUIRE(drillcpp_string_loads(str, depth, 0.0, 0.2, loads, DRILLCPP_STR_COLUMNS) == DRILLCPP_OK);
  starved("string_loads", [&] { return drillcpp_string_loads(str, depth, 0.0, 0.2, loads, DRILLCPP_STR_COLUMNS); });
  starved("string_loads NaN", [&] { return drillcpp_string_loads(str, NAN, 0.0, 0.2, loads, DRILLCPP_STR_COLUMNS); });
  drillcpp_string* str2 = nullptr;
  starved("string_create", [&] { return drillcpp_string_create(c, &str2); });
  REQUIRE(str2 == nullptr);
  drillcpp_string_destroy(str);
  std::printf("%d error paths with malloc failing (%ld allocations refused): %d let an exception out\n", calls,
              refused.load(), escapes);
  REQUIRE(refused > 0);  // the test did starve something
  REQUIRE(escapes == 0);
  // And with memory back, the refusal's message reaches a handle-less caller.
  REQUIRE(drillcpp_bit_params_msg(-1, 1, 1, 1, 1, &a1, &a2, msg, sizeof msg) == DRILLCPP_ERR_INVALID);
  std::printf("bit_params_msg: %s\n", msg);
  REQUIRE(std::string(msg).find("radius") != std::string::npos);
  char tiny[8];
  REQUIRE(drillcpp_bit_params_msg(0.1, -1, 1, 1, 1, &a1, &a2, tiny, sizeof tiny) == DRILLCPP_ERR_INVALID);
  REQUIRE(std::strlen(tiny) == sizeof tiny - 1);  // truncated, terminated
  REQUIRE(drillcpp_bit_params_msg(0.1, 60e6, 0.6, 0.011, 60e6, &a1, &a2, msg, sizeof msg) == DRILLCPP_OK);
  REQUIRE(msg[0] == '\0' && a1 > 0 && a2 > 0);
  drillcpp_obs_destroy(o);
  drillcpp_sim_destroy(s);
  drillcpp_case_destroy(c);
  return 0;
}
