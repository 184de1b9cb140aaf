// Observer latency, the rig software's view (issue 12): per-sample
// drillcpp_obs_update time at 100 Hz on the 1750 m case (cases/paper_1750m.toml)
// at 1 m and 2.5 m cells, through the C ABI of the shared library, called as
// a live feed calls it: update (the latency: sample in, estimate out), then
// drillcpp_obs_prepare before the next sample (the rest of the string, off
// the critical path, timed apart). The truth is the simulator on a coarse
// grid (10 m): off bottom, tagging, drilling. Prints one JSON line per cell
// size: p50, p99, p99.9 and max of update in microseconds over all samples,
// prepare's p50 and p99.9, the realtime factor (sample interval / mean of
// update + prepare) and the allocations counted during both (malloc
// interposed, as in tests/cpp/test_no_alloc.cpp).
// The machine's own jitter beside it: after each update the same loop times
// a register-only computation (no memory, no calls) sized to the updates'
// median, so both see the same interrupts, steal and neighbours; its
// percentiles are the floor any code doing that much work per sample meets
// on this machine ("platform_*"), and "excess_p999_us" is what the observer
// adds above it. Usage:
//   drillcpp_bench_observer CASE.toml [--samples N]     (default 100000)
#include <drillcpp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

static std::atomic<bool> armed{false};
static std::atomic<long> allocations{0};
extern "C" void* __libc_malloc(size_t);
extern "C" void* malloc(size_t n) {
  if (armed) ++allocations;
  return __libc_malloc(n);
}

// A register-only computation of `iters` dependent multiply-adds.
static double spin(long iters) {
  double x = 1.0;
  for (long i = 0; i < iters; ++i) {
    x = x * 1.0000001 + 1e-9;
    asm volatile("" : "+x"(x));  // kept in a register, not folded
  }
  return x;
}

static double percentile(std::vector<double> s, double q) {
  const size_t k = std::min(s.size() - 1, static_cast<size_t>(q * static_cast<double>(s.size())));
  std::nth_element(s.begin(), s.begin() + static_cast<long>(k), s.end());
  return s[k];
}

// The median of [first, last) using `scratch` (no allocation).
static double median_of(const double* first, const double* last, std::vector<double>& scratch) {
  scratch.assign(first, last);
  const auto mid = scratch.begin() + (last - first) / 2;
  std::nth_element(scratch.begin(), mid, scratch.end());
  return *mid;
}

// The platform loop follows the updates: every kWindow samples its length
// is rescaled to the median update of that window (the work per sample
// changes with the phase of the log).
constexpr long kWindow = 1000;
static long rescale(long iters, const double* up, const double* sp, std::vector<double>& scratch) {
  const double u = median_of(up, up + kWindow, scratch), s = median_of(sp, sp + kWindow, scratch);
  return std::max(1L, static_cast<long>(static_cast<double>(iters) * u / std::max(s, 1e-3)));
}

// The first n samples through `o` as a live feed calls it: update (timed
// into us), the platform loop (floor_us), prepare (prep_us); every kWindow
// samples the platform loop is rescaled. Returns its last length.
static long samples(drillcpp_obs* o, const std::vector<double>& meas, long n, long iters, std::vector<double>& us,
                    std::vector<double>& floor_us, std::vector<double>& prep_us, std::vector<double>& scratch,
                    double& sink) {
  double est[DRILLCPP_EST_COLUMNS];
  for (long i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const auto t0 = std::chrono::steady_clock::now();
    drillcpp_obs_update(o, &meas[k * DRILLCPP_MEAS_COLUMNS], DRILLCPP_MEAS_COLUMNS, est, DRILLCPP_EST_COLUMNS);
    const auto t1 = std::chrono::steady_clock::now();
    sink += spin(iters);
    const auto t2 = std::chrono::steady_clock::now();
    drillcpp_obs_prepare(o);
    const auto t3 = std::chrono::steady_clock::now();
    us[k] = std::chrono::duration<double, std::micro>(t1 - t0).count();
    floor_us[k] = std::chrono::duration<double, std::micro>(t2 - t1).count();
    prep_us[k] = std::chrono::duration<double, std::micro>(t3 - t2).count();
    if ((i + 1) % kWindow == 0) iters = rescale(iters, &us[k + 1 - kWindow], &floor_us[k + 1 - kWindow], scratch);
  }
  return iters;
}

static drillcpp_case* load(const char* path, double cell_size) {
  drillcpp_case* c = nullptr;
  if (drillcpp_case_load_file(path, &c) != DRILLCPP_OK) {
    std::fprintf(stderr, "bench_observer: %s\n", c ? drillcpp_case_errmsg(c) : "out of memory");
    std::exit(1);
  }
  drillcpp_case_set(c, DRILLCPP_P_CELL_SIZE, cell_size);
  drillcpp_case_set(c, DRILLCPP_P_SAMPLE, 0.01);  // 100 Hz
  return c;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: drillcpp_bench_observer CASE.toml [--samples N]\n");
    return 2;
  }
  long n = 100000;
  for (int i = 2; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--samples")) n = std::atol(argv[i + 1]);
  // The truth: n samples of the simulator at 10 m cells.
  drillcpp_case* tc = load(argv[1], 10.0);
  drillcpp_sim* sim = nullptr;
  if (drillcpp_sim_create(tc, &sim) != DRILLCPP_OK) return 1;
  std::vector<double> out(static_cast<size_t>(n) * DRILLCPP_SIM_COLUMNS), meas(static_cast<size_t>(n) * DRILLCPP_MEAS_COLUMNS);
  drillcpp_sim_run(sim, static_cast<size_t>(n), nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS);
  for (long i = 0; i < n; ++i) {
    const double* r = &out[static_cast<size_t>(i) * DRILLCPP_SIM_COLUMNS];
    double* m = &meas[static_cast<size_t>(i) * DRILLCPP_MEAS_COLUMNS];
    m[DRILLCPP_MEAS_TIME] = r[DRILLCPP_COL_TIME];
    m[DRILLCPP_MEAS_OMEGA_TD] = r[DRILLCPP_COL_OMEGA_TD];
    m[DRILLCPP_MEAS_TORQUE] = r[DRILLCPP_COL_TAU_TOP];
    m[DRILLCPP_MEAS_ROP] = r[DRILLCPP_COL_ROP];
    m[DRILLCPP_MEAS_BIT_DEPTH] = r[DRILLCPP_COL_BIT_DEPTH];
    m[DRILLCPP_MEAS_HOLE_DEPTH] = r[DRILLCPP_COL_HOLE_DEPTH];
    m[DRILLCPP_MEAS_WOB] = r[DRILLCPP_COL_WOB];
    m[DRILLCPP_MEAS_ON_BOTTOM] = NAN;
  }
  drillcpp_sim_destroy(sim);
  drillcpp_case_destroy(tc);
  for (double h : {1.0, 2.5}) {
    drillcpp_case* c = load(argv[1], h);
    drillcpp_obs* o = nullptr;
    // A pilot observer sizes the platform loop before the measurement, timed
    // as in it (right after an update: the core's clock after the solver's
    // vector code is part of what both see).
    std::vector<double> us(static_cast<size_t>(n)), floor_us(us.size()), prep_us(us.size()), scratch;
    scratch.reserve(static_cast<size_t>(kWindow));
    double sink = 0;
    long iters = 1000;
    if (drillcpp_obs_create(c, &o) != DRILLCPP_OK) {
      std::fprintf(stderr, "bench_observer: %s\n", drillcpp_case_errmsg(c));
      return 1;
    }
    iters = samples(o, meas, std::min(n, 5 * kWindow), iters, us, floor_us, prep_us, scratch, sink);
    drillcpp_obs_destroy(o);
    if (drillcpp_obs_create(c, &o) != DRILLCPP_OK) return 1;
    size_t nodes = 0;
    drillcpp_obs_nodes(o, &nodes);
    allocations = 0;
    armed = true;
    samples(o, meas, n, iters, us, floor_us, prep_us, scratch, sink);
    armed = false;
    double mean = 0, work = 0;
    for (size_t i = 0; i < us.size(); ++i) {
      mean += us[i] / static_cast<double>(n);
      work += (us[i] + prep_us[i]) / static_cast<double>(n);
    }
    const double p999 = percentile(us, 0.999), floor_p999 = percentile(floor_us, 0.999);
    std::printf("{\"case\": \"paper_1750m\", \"impl\": \"observer_update\", \"cell_size_m\": %g, \"nodes\": %zu, "
                "\"samples\": %ld, \"sample_hz\": 100, \"p50_us\": %.1f, \"p99_us\": %.1f, \"p999_us\": %.1f, "
                "\"max_us\": %.1f, \"mean_us\": %.1f, \"realtime_factor\": %.1f, \"allocations\": %ld, "
                "\"platform_p50_us\": %.1f, \"platform_p99_us\": %.1f, \"platform_p999_us\": %.1f, "
                "\"platform_max_us\": %.1f, \"excess_p999_us\": %.1f, \"prepare_p50_us\": %.1f, "
                "\"prepare_p999_us\": %.1f}\n",
                h, nodes, n, percentile(us, 0.5), percentile(us, 0.99), p999, *std::max_element(us.begin(), us.end()),
                mean, 1e4 / work, allocations.load(), percentile(floor_us, 0.5), percentile(floor_us, 0.99), floor_p999,
                *std::max_element(floor_us.begin(), floor_us.end()), p999 - floor_p999, percentile(prep_us, 0.5),
                percentile(prep_us, 0.999));
    if (sink == 0) std::printf("\n");  // keeps the loop's result alive
    drillcpp_obs_destroy(o);
    drillcpp_case_destroy(c);
  }
  return 0;
}
