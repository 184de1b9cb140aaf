// drillcpp benchmark: the built-in 1750 m case at several cell sizes, against
// a hand-written C loop of the same upwind update at the same cell count.
// One JSON line per run. Usage:
//   drillcpp_bench                      all cell sizes (1, 2.5, 10 m), 20 s simulated each
//   drillcpp_bench --cell-size 2.5 --duration 60 --only-sim
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <string>
#include <vector>

#include "c_reference.h"
#include "simulator.hpp"

using namespace drillcpp;
using Clock = std::chrono::steady_clock;

static CaseSpec paper_case(double cell_size) {
  const double deg = M_PI / 180;
  CaseSpec c;
  SectionSpec dp{"drill pipe", 1550, 0.127, 0.1086, 79.3e9, 7850, 0.0841, 0, 0};
  SectionSpec dc{"collars", 200, 0.1715, 0.0714, 79.3e9, 7850, 0, 0, 0};
  c.sections = {dp, dc};
  c.survey_md = {0, 400, 1000, 2500};
  c.survey_inc = {0, 0, 40 * deg, 40 * deg};
  c.survey_azi = {30 * deg, 30 * deg, 30 * deg, 30 * deg};
  c.normal_force = NormalForceModel::SoftString;
  c.mud_density = 1200;
  c.mu_static = 0.42;
  c.mu_kinetic = 0.29;
  c.viscous_damping = 0.02;
  const double t[] = {0, 5}, v[] = {0, 65 * M_PI / 30};
  c.setpoint = Schedule("setpoint", t, v, 2);
  c.grid = GridRequest{0, cell_size, 0.01};
  return c;
}

// The coupled axial-torsional base case of the 2019 paper (cases/axial_2019.toml):
// 2000 m of 127/108 mm pipe, depth-of-cut bit, drilling at 120 RPM and 30 m/h.
static CaseSpec axial_case(double cell_size) {
  CaseSpec c;
  c.sections = {SectionSpec{"drill pipe", 2000, 0.127, 0.108, 77e9, 8000, 0, 0, 0}};  // E: the table's 200e9
  c.survey_md = {0, 3000};
  c.survey_inc = {0, 0};
  c.survey_azi = {0, 0};
  c.viscous_damping = 1.0;
  c.top_drive.mode = TopDriveMode::Speed;
  const double t[] = {0, 5}, v[] = {0, 120 * M_PI / 30}, r[] = {0, 30 / 3600.0};
  c.setpoint = Schedule("setpoint", t, v, 2);
  c.rop = Schedule("rop", t, r, 2);
  c.grid = GridRequest{0, cell_size, 0.01};
  c.bit.model = BitModel::DepthOfCut;
  c.bit.radius = 0.108;
  c.bit.specific_energy = 60e6;
  c.bit.mu_gamma = 0.6;
  c.bit.wear_flat = 0.011;
  c.bit.contact_stress = 60e6;
  c.bit_depth = c.hole_depth = 2000;
  c.axial.enabled = true;
  c.axial.damping = 1.0;
  return c;
}

// The hand-written C loop of the same update (bench/c_reference.c), with the
// same boundary conditions as the benchmark case's structure (top speed, free bit).
struct CRef {
  int n;
  std::vector<double> bufa[2], bufb[2], cap;
  int cur = 0;
  double ev, wc;
  CRef(int nodes, double dt) : n(nodes), cap(nodes, 1e-4), ev(std::exp(-0.02 * dt)), wc(0.1) {
    for (int i = 0; i < 2; ++i) { bufa[i].assign(n + 1, 0.1); bufb[i].assign(n + 1, 0.1); }
  }
  double* alpha() { return bufa[cur].data(); }
  double* beta() { return bufb[cur].data() + 1; }
  template <class Kernel>
  void step(Kernel kernel, double mus, double muk) {
    const int nxt = 1 - cur;
    kernel(n, alpha(), beta(), cap.data(), bufa[nxt].data(), bufb[nxt].data(), ev, wc, mus, muk);
    cur = nxt;
    alpha()[0] = 2.0 - beta()[0];
    beta()[n - 1] = alpha()[n - 1];
  }
};

struct Result {
  int cells, nodes;
  double ns_per_update, realtime, wall;
};

static Result run_sim(double cell_size, double duration, bool axial = false) {
  Simulator sim(axial ? axial_case(cell_size) : paper_case(cell_size));
  const int samples = static_cast<int>(std::lround(duration / 0.01));
  double out[kSimColumns];
  const auto t0 = Clock::now();
  for (int i = 0; i < samples; ++i) sim.step(nullptr, out);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double steps = double(samples) * sim.grid().steps_per_sample;
  if (!std::isfinite(out[kColOmegaBit])) std::exit(3);
  const int nodes = sim.grid().nodes + sim.model().axial_grid.nodes;  // both wave families
  return {nodes - static_cast<int>(sim.sections().size() + sim.model().axial_sections.size()), nodes, wall / (steps * nodes) * 1e9, duration / wall, wall};
}

template <class Kernel>
static double run_cref(Kernel kernel, int nodes, double dt, long steps) {
  CRef r(nodes, dt);
  const auto t0 = Clock::now();
  for (long s = 0; s < steps; ++s) r.step(kernel, 0.42, 0.29);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!std::isfinite(r.alpha()[nodes / 2])) std::exit(3);
  return wall / (double(steps) * nodes) * 1e9;
}

int main(int argc, char** argv) {
  std::vector<double> sizes{1.0, 2.5, 10.0};
  double duration = 20;
  bool only_sim = false, axial = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--cell-size") && i + 1 < argc) sizes = {std::atof(argv[++i])};
    else if (!std::strcmp(argv[i], "--duration") && i + 1 < argc) duration = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--only-sim")) only_sim = true;
    else if (!std::strcmp(argv[i], "--axial")) axial = true;
    else { std::fprintf(stderr, "usage: drillcpp_bench [--cell-size M] [--duration S] [--only-sim] [--axial]\n"); return 2; }
  }
  if (!(duration > 0) || sizes[0] <= 0) { std::fprintf(stderr, "drillcpp_bench: bad --duration or --cell-size\n"); return 2; }
  const int reps = only_sim ? 1 : 3;  // best of 3: the machine is shared
  if (axial) {  // the coupled model only: 2000 m base case (cells counts torsional + axial)
    const double h = sizes.size() == 1 ? sizes[0] : 2.0;
    Result r = run_sim(h, duration, true);
    for (int i = 1; i < 3; ++i) {
      const Result again = run_sim(h, duration, true);
      if (again.wall < r.wall) r = again;
    }
    std::printf("{\"case\": \"axial_2019\", \"impl\": \"drillcpp coupled axial-torsional\", \"cell_size_m\": %g, "
                "\"cells\": %d, \"ns_per_cell_update\": %.3f, \"realtime_factor\": %.1f, \"wall_s\": %.4f}\n",
                h, r.cells, r.ns_per_update, r.realtime, r.wall);
    return 0;
  }
  for (double h : sizes) {
    Result r = run_sim(h, duration);
    for (int i = 1; i < reps; ++i) {
      const Result again = run_sim(h, duration);
      if (again.wall < r.wall) r = again;
    }
    if (only_sim) {
      std::printf("{\"case\": \"paper_1750m\", \"impl\": \"drillcpp\", \"cell_size_m\": %g, \"cells\": %d, "
                  "\"ns_per_cell_update\": %.3f, \"realtime_factor\": %.1f, \"wall_s\": %.4f}\n",
                  h, r.cells, r.ns_per_update, r.realtime, r.wall);
      continue;
    }
    Simulator probe(paper_case(h));
    const long steps = static_cast<long>(std::lround(duration / probe.grid().dt));
    double ref = 1e300, ref_avx = 1e300;
    for (int i = 0; i < reps; ++i) {
      ref = std::min(ref, run_cref(cref_step, r.nodes, probe.grid().dt, steps));
      ref_avx = std::min(ref_avx, run_cref(cref_step_dispatch, r.nodes, probe.grid().dt, steps));
    }
    std::printf("{\"case\": \"paper_1750m\", \"impl\": \"drillcpp\", \"cell_size_m\": %g, \"cells\": %d, "
                "\"ns_per_cell_update\": %.3f, \"realtime_factor\": %.1f, "
                "\"c_reference_ns_per_cell_update\": %.3f, \"c_reference_dispatch_ns_per_cell_update\": %.3f, "
                "\"ratio_to_c_reference\": %.2f, \"ratio_to_c_reference_dispatch\": %.2f}\n",
                h, r.cells, r.ns_per_update, r.realtime, ref, ref_avx, r.ns_per_update / ref, r.ns_per_update / ref_avx);
  }
  return 0;
}
