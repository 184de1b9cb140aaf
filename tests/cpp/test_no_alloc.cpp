// Proves that step, run, profile and info calls allocate nothing: malloc and
// friends are interposed (the executable's definitions win over libc's for the
// shared library too) and counted while `armed` is set.
#include <malloc.h>

#include <atomic>
#include <vector>

#include "common_case.hpp"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);

static std::atomic<bool> armed{false};
static std::atomic<long> count{0};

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

int main() {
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
  REQUIRE(drillcpp_sim_run(s, 2000, nullptr, out.data()) == DRILLCPP_OK);  // off bottom, tag, WOB ramp
  for (int i = 0; i < 10; ++i) REQUIRE(drillcpp_sim_step(s, row.data()) == DRILLCPP_OK);
  REQUIRE(drillcpp_sim_run(s, 500, in.data(), out.data()) == DRILLCPP_OK);
  for (int p = DRILLCPP_PROF_X; p <= DRILLCPP_PROF_MD; ++p) REQUIRE(drillcpp_sim_profile(s, p, prof.data(), n) == DRILLCPP_OK);
  REQUIRE(drillcpp_sim_info(s, DRILLCPP_INFO_BREAKOFF_TORQUE, &v) == DRILLCPP_OK);
  REQUIRE(drillcpp_sim_reset(s) == DRILLCPP_OK);
  REQUIRE(drillcpp_sim_run(s, 100, nullptr, out.data()) == DRILLCPP_OK);
  armed = false;
  std::printf("allocations during step/run/profile/info/reset: %ld\n", count.load());
  REQUIRE(count == 0);
  REQUIRE(out[99 * DRILLCPP_SIM_COLUMNS + DRILLCPP_COL_OMEGA_TD] > 0);
  drillcpp_sim_destroy(s);
  drillcpp_case_destroy(c);
  return 0;
}
