// Unit checks of core pieces against closed forms and brute force.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "bit.hpp"
#include "geometry.hpp"
#include "junction.hpp"
#include "schedule.hpp"
#include "sliding_window.hpp"
#include "top_drive.hpp"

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

// The reflection coefficient of the top for an upgoing wave: beta(0) = Re(e^{iWt})
// arrives, the top drive sends alpha(0) = 2 omega_TD - beta(0) back down;
// R = alpha/beta at W, by projection over whole periods once settled.
static std::complex<double> top_reflection(const TopDriveParams& p, double zeta, double W, double mode_omega) {
  const double dt = 1e-3;
  TopDrive td(p, dt, zeta, mode_omega);
  td.reset();
  const int per = static_cast<int>(std::lround(2 * M_PI / W / dt)), settle = 300 * per / 10, n = 10 * per;
  const double w = 2 * M_PI / (per * dt);  // whole periods on the grid
  std::complex<double> acc = 0;
  for (int k = 1; k <= settle + n; ++k) {
    const double t = k * dt, b = std::cos(w * t);
    const double a = 2 * td.step(0.0, zeta, b) - b;
    if (k > settle) acc += a * std::exp(std::complex<double>(0, -w * t));
  }
  return 2.0 * acc / static_cast<double>(n);
}

static void top_drive_checks() {
  // Well B: top section zeta = 498 N m s/rad, first mode 0.786 rad/s, PI stick-slip period 10 s.
  const double zeta = 498.26, w1 = 0.7857, ws = 2 * M_PI / 10.0;
  TopDriveParams p;
  p.inertia = 2900, p.kp = 38e3, p.ki = 100e3, p.filter_s = 1, p.band_q = 0.3;
  p.engage_s = 1e-9;  // the controllers engaged from the first step (0 waits for the string to turn)
  const std::complex<double> i(0, 1);
  for (double W : {ws, w1}) {
    const std::complex<double> ztd = p.inertia * i * W + p.kp + p.ki / (i * W);
    const std::complex<double> r_pi = top_reflection(p, zeta, W, w1), exact = (zeta - ztd) / (zeta + ztd);
    REQUIRE(std::abs(r_pi - exact) < 0.01 && std::abs(r_pi) > 0.95);  // PI: a held end, R ~ -1
    TopDriveParams q = p;
    q.mode = TopDriveMode::Impedance;
    const double r_imp = std::abs(top_reflection(q, zeta, W, w1));
    q.mode = TopDriveMode::SoftTorque;
    const double r_soft = std::abs(top_reflection(q, zeta, W, w1));
    std::printf("top reflection at %.3f rad/s: |R| PI %.3f, impedance %.3f, softtorque %.3f\n", W, std::abs(r_pi),
                r_imp, r_soft);
    REQUIRE(r_imp < 0.12 && r_soft < 0.15);
    if (W == w1) REQUIRE(r_soft < 0.02);  // tuned at the mode: Z = zeta there
    // Against the laws with an ideal speed loop (docs/CONTROLLERS.md): impedance
    // R = -1/(1 + i W T_s), T_s two mode periods; softtorque R = (H - 1)/(H + 1), H the band-pass.
    REQUIRE(std::abs(r_imp - 1 / std::abs(1.0 + i * W * (4 * M_PI / w1))) < 0.01);
    const std::complex<double> H = (i * W * w1 / p.band_q) / (w1 * w1 - W * W + i * W * w1 / p.band_q);
    REQUIRE(std::abs(r_soft - std::abs((H - 1.0) / (H + 1.0))) < 0.01);
  }
  // The impedance is the top section's unless given; a wrong Z reflects (Z/zeta = 4: R ~ 0.6).
  TopDriveParams q = p;
  q.mode = TopDriveMode::Impedance;
  q.impedance = 4 * zeta;
  REQUIRE(std::abs(std::abs(top_reflection(q, zeta, w1, w1)) - 0.6) < 0.1);
  REQUIRE(TopDrive(p, 1e-3, zeta, w1).impedance() == zeta && TopDrive(q, 1e-3, zeta, w1).impedance() == 4 * zeta);
}

// The first torsional mode against closed forms: a uniform string held at the top and
// free at the bit has w = pi c / (2 L); two sections: tan(w t1) tan(w t2) = z1 / z2.
static void first_mode_checks() {
  auto section = [](double L, double c, double zeta) {
    Section s;
    s.spec.length = L;
    s.c = c;
    s.zeta = zeta;
    return s;
  };
  const double c = 3000;
  REQUIRE(std::abs(first_mode_omega({section(2000, c, 400)}) / (M_PI * c / 4000) - 1) < 1e-9);
  const std::vector<Section> two = {section(2270, 2788, 498), section(230, 2788, 10300)};
  const double w = first_mode_omega(two), t1 = 2270 / 2788.0, t2 = 230 / 2788.0;
  REQUIRE(std::abs(std::tan(w * t1) * std::tan(w * t2) - 498.0 / 10300) < 1e-6 && w < M_PI / (2 * (t1 + t2)));
}

int main() {
  top_drive_checks();
  first_mode_checks();
  junction_checks();
  bit_checks();
  window_checks();
  schedule_checks();
  std::printf("core checks passed\n");
  return 0;
}
