// Unit checks of core pieces against closed forms and brute force.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "bit.hpp"
#include "junction.hpp"
#include "schedule.hpp"
#include "sliding_window.hpp"

#include "require.hpp"

using namespace drillcpp;

static void junction_checks() {
  // MODEL.md §11: Z = 7.23 gives R = -0.757, T = 0.243 for a downgoing velocity wave.
  REQUIRE(std::abs(junction_reflection(7.23) + 0.757) < 5e-4);
  REQUIRE(std::abs(junction_transmission(7.23) - 0.243) < 5e-4);
  // omega and tau continuous for arbitrary incoming invariants.
  const double za = 500, zb = 3615, Z = zb / za, aa = 1.3, bb = -0.4;
  const JunctionOut o = junction(Z, aa, bb);
  REQUIRE(std::abs(0.5 * (aa + o.beta_a) - 0.5 * (o.alpha_b + bb)) < 1e-12);
  REQUIRE(std::abs(za * (aa - o.beta_a) - zb * (o.alpha_b - bb)) < 1e-9);
}

static void bit_checks() {
  BitParams p{2.2e6, 4.6e3, 0.05};
  const double zeta = 3000, v = 30.0 / 3600;
  for (double alpha : {1.0, 3.0, 5.0, 8.0, 20.0}) {
    const BitState s = solve_bit(p, alpha, zeta, v, true, 1.0);
    // Boundary relation omega = alpha - tau/zeta always holds.
    REQUIRE(std::abs(s.omega - (alpha - s.tau / zeta)) < 1e-9);
    if (s.omega > p.omega_c) REQUIRE(std::abs(s.tau - (p.a2 + p.a1 * v / s.omega)) < 1e-6 * s.tau);
    if (s.stuck) REQUIRE(s.tau <= p.a2 + p.a1 * v / p.omega_c);
  }
  const BitState stuck = solve_bit(p, 1.0, zeta, 0.0, true, 0.0);  // 3 kN m < a2: held
  REQUIRE(stuck.stuck && stuck.omega == 0 && std::abs(stuck.tau - 3000) < 1e-9);
  const BitState free_bit = solve_bit(p, 4.0, zeta, v, false, 0.0);
  // Hysteresis: the same alpha gives a turning bit if it was turning, a stuck one if not.
  const BitState turning = solve_bit(p, 8.0, zeta, v, true, 8.0);
  const BitState resting = solve_bit(p, 8.0, zeta, v, true, 0.0);
  REQUIRE(!turning.stuck && turning.omega > 1.0 && resting.stuck);
  REQUIRE(free_bit.tau == 0 && free_bit.omega == 4.0);
  // Helper: MODEL.md §8 numbers.
  REQUIRE(std::abs(bit_a1(0.108, 60e6) - 2.2e6) < 0.01e6);
  REQUIRE(std::abs(bit_a2(0.108, 0.6, 1.0, 0.011, 60e6) - 4.6e3) < 0.05e3);
}

static void window_checks() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int cap : {1, 2, 7, 50}) {
    SlidingWindow w(cap);
    std::vector<double> hist;
    for (int i = 0; i < 500; ++i) {
      const double v = u(rng);
      w.push(v);
      hist.push_back(v);
      const auto first = hist.end() - std::min<long>(cap, hist.size());
      REQUIRE(w.max() == *std::max_element(first, hist.end()));
      REQUIRE(w.min() == *std::min_element(first, hist.end()));
      double sum = 0;
      for (auto it = first; it != hist.end(); ++it) sum += *it;
      REQUIRE(std::abs(w.mean() - sum / (hist.end() - first)) < 1e-9);
    }
  }
}

static void schedule_checks() {
  const double t[] = {0, 10, 20}, v[] = {0, 5, 5};
  Schedule s("s", t, v, 3);
  std::size_t c = 0;
  REQUIRE(s.at(-1, c) == 0 && s.at(5, c) == 2.5 && s.at(15, c) == 5 && s.at(99, c) == 5);
  REQUIRE(s.at(2, c) == 1.0);  // going back in time resets the cursor
  bool threw = false;
  const double bad[] = {0, 0};
  try { Schedule("x", bad, v, 2); } catch (const InputError&) { threw = true; }
  REQUIRE(threw);
}

int main() {
  junction_checks();
  bit_checks();
  window_checks();
  schedule_checks();
  std::printf("core checks passed\n");
  return 0;
}
