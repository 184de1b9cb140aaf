// The characteristic grid (cpp/geometry.cpp, docs/NUMERICS.md "Grid"): the
// rounding bounds over many random strings, the refusal of a section shorter
// than a cell, and Grid::warnings.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "errors.hpp"
#include "geometry.hpp"

#include "require.hpp"

using namespace drillcpp;

static SectionSpec sec(const std::string& name, double length, double od = 0.2, double id = 0.07, double G = 61e9,
                       double rho = 7850) {
  SectionSpec s;
  s.name = name;
  s.length = length;
  s.od = od;
  s.id = id;
  s.shear_modulus = G;
  s.density = rho;
  return s;
}

static GridRequest cells(int n, double sample_s = 0.01) {
  GridRequest r;
  r.cells = n;
  r.sample_s = sample_s;
  return r;
}

static bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

// Throws or returns the InputError message ("" if none).
static std::string refusal(const std::vector<SectionSpec>& specs, const GridRequest& req) {
  std::vector<Section> s = make_sections(specs);
  try {
    make_grid(s, req);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Over random strings: either the grid is refused because a section's travel
// time is below one step, or the cumulative positions are within half a step
// of sum t_i/dt at every junction, each section is within one cell of t_i/dt,
// and c_eff/c obeys the bound that follows (r = t_i/dt >= 1):
// r/(r+1) < c_eff/c < min(2, r/(r-1)).
static void random_strings() {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(0, 1);
  auto logu = [&](double lo, double hi) { return lo * std::pow(hi / lo, u(rng)); };
  int built = 0, refused = 0;
  double worst_junction = 0, worst_section = 0, worst_axial_junction = 0, worst_axial_clamped = 0;
  int axial_clamped = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const int nsec = 1 + static_cast<int>(u(rng) * 10);
    std::vector<SectionSpec> specs;
    for (int i = 0; i < nsec; ++i)
      specs.push_back(sec("s" + std::to_string(i), logu(0.05, 3000), 0.2, 0.07, logu(2e10, 2e11), logu(2000, 20000)));
    GridRequest req;
    if (u(rng) < 0.5) {
      req.cells = 1 + static_cast<int>(logu(1, 20000));
    } else {
      req.cell_size = logu(0.05, 500);
    }
    req.sample_s = logu(1e-4, 0.1);
    std::vector<Section> s = make_sections(specs);
    double T = 0, L = 0, t_min = INFINITY;
    for (const Section& x : s) {
      T += x.travel_time();
      L += x.spec.length;
      t_min = std::min(t_min, x.travel_time());
    }
    const double n_target = req.cells ? req.cells : std::max(1.0, std::round(L / req.cell_size));
    if (std::ceil(req.sample_s / (T / n_target)) * T / req.sample_s > 2e6) continue;  // over the cell limit
    Grid g;
    try {
      g = make_grid(s, req);
    } catch (const InputError& e) {
      // Refused only for a string shorter than 1 m in all (no drill string
      // is: a length in another unit), for a section shorter than one step,
      // naming it, or for more internal steps per output sample than one
      // call may take.
      if (L < 1.0) {
        REQUIRE(contains(e.what(), "shorter than any drill string (1 m at least)"));
        ++refused;
        continue;
      }
      const double m = std::ceil(req.sample_s / (T / n_target) * (1 - 1e-12));
      if (m > 1e7) {
        REQUIRE(contains(e.what(), "internal steps per output sample"));
        ++refused;
        continue;
      }
      REQUIRE(t_min < req.sample_s / m);
      REQUIRE(contains(e.what(), "is shorter than one cell"));
      ++refused;
      continue;
    }
    REQUIRE(L >= 1.0);  // a shorter string is refused
    ++built;
    REQUIRE(std::abs(g.dt * g.steps_per_sample - req.sample_s) < 1e-12 * req.sample_s);
    double cum = 0;
    std::int64_t n = 0;
    bool distorted = false;
    for (const Section& x : s) {
      const double r = x.travel_time() / g.dt;
      REQUIRE(r >= 1 - 1e-9);
      REQUIRE(x.cells >= 1);
      cum += x.travel_time();
      n += x.cells;
      const double dj = std::abs(n - cum / g.dt), ds = std::abs(x.cells - r);
      REQUIRE(dj <= 0.5 + 1e-9);  // every junction and the bit within half a step
      REQUIRE(ds < 1);            // each section within one cell (not half)
      worst_junction = std::max(worst_junction, dj);
      worst_section = std::max(worst_section, ds);
      const double q = x.c_eff / x.c;
      REQUIRE(q > r / (r + 1) - 1e-12 && q < 2);
      if (r > 1) REQUIRE(q < r / (r - 1) + 1e-12);
      if (r >= 5) REQUIRE(std::abs(q - 1) <= kMaxSpeedDistortion + 1e-12);
      distorted = distorted || std::abs(q - 1) > kMaxSpeedDistortion;
      REQUIRE(contains(g.warnings, "[" + std::to_string(&x - s.data()) + "] (" + x.spec.name + "): its") ==
              (std::abs(q - 1) > kMaxSpeedDistortion));
    }
    // The axial grid on the same dt (MODEL.md §12, E = 2.6 G as steel): cumulative
    // rounding again; a section the axial wave crosses in under half a step
    // still gets one cell (the clamp), which the later sections absorb.
    {
      std::vector<Section> st = s;
      for (Section& x : st) x.spec.youngs_modulus = 2.6 * x.spec.shear_modulus;
      Grid ga;
      const std::vector<Section> a = axial_sections(st, ga, g.dt);
      double cum_a = 0;
      std::int64_t na = 0;
      int clamps = 0;
      for (const Section& x : a) {
        const double r = x.travel_time() / g.dt;
        REQUIRE(x.cells >= 1 && std::abs(x.c_eff * g.dt * x.cells - x.spec.length) < 1e-9 * x.spec.length);
        cum_a += x.travel_time();
        const std::int64_t before = na;
        na += x.cells;
        if (std::llround(cum_a / g.dt) - before < 1) ++clamps;
        const double dj = std::abs(na - cum_a / g.dt);
        REQUIRE(dj <= 0.5 + 2 * clamps + 1e-9);
        if (clamps == 0) {
          REQUIRE(std::abs(x.cells - r) < 1);
          worst_axial_junction = std::max(worst_axial_junction, dj);
        } else {
          worst_axial_clamped = std::max(worst_axial_clamped, dj);
        }
        axial_clamped += clamps > 0 && &x == &a.back();
      }
      REQUIRE(std::abs(ga.travel_time - cum_a) < 1e-12 * cum_a);
      REQUIRE(ga.nodes == static_cast<int>(na + a.size()));
    }
    const bool fine = g.dt < 0.5 * T / n_target;
    REQUIRE(contains(g.warnings, "times finer than requested") == fine);
    REQUIRE(g.warnings.empty() == !(distorted || fine));
  }
  // Both kinds of outcome occurred, and the per-section error really goes past
  // one half (so the documented bound of 1 is the right one).
  REQUIRE(built > 5000 && refused > 1000);
  REQUIRE(worst_junction > 0.49 && worst_section > 0.9);
  std::printf("axial grid: worst junction/bit travel-time error %.3f steps without a clamped section, %.3f after "
              "one (%d strings of %d with a clamped section)\n",
              worst_axial_junction, worst_axial_clamped, axial_clamped, built);
  REQUIRE(worst_axial_junction <= 0.5 + 1e-9);
  std::printf("grid: %d built, %d refused, worst junction %.4f, worst section %.4f\n", built, refused, worst_junction,
              worst_section);
}

// The case: a 1 cm crossover sub. The old grid shrank dt until the sub
// had a cell (700 cells -> 250 037); now the case is refused with the fix.
static void one_cm_sub() {
  const std::vector<SectionSpec> specs = {sec("drill pipe", 2270, 0.146529, 0.123024), sec("hwdp", 100, 0.127, 0.0762),
                                          sec("collars", 100), sec("crossover sub", 0.01, 0.17, 0.07),
                                          sec("collars 2", 30)};
  const std::string msg = refusal(specs, cells(700));
  std::printf("refusal: %s\n", msg.c_str());
  REQUIRE(contains(msg, "section[3] (crossover sub) is shorter than one cell: its length is 0.01 m"));
  REQUIRE(contains(msg, "numerics.cells = 700"));
  REQUIRE(contains(msg, "merge it into section[2] (collars) with length_m = 100.01 and density_kg_m3 = "));
  REQUIRE(contains(msg, "numerics.cells >= "));
  REQUIRE(msg.find('\n') == std::string::npos);  // one line for the CLI
  // The fixes it names work (sufficient, not minimal: the sample_s adjustment
  // shrinks dt a little further): the stated cell count ...
  const std::size_t at = msg.find("numerics.cells >= ") + 18;
  const int n = std::stoi(msg.substr(at));
  REQUIRE(refusal(specs, cells(n)).empty());
  // ... the stated cell size ...
  GridRequest bycs;
  const std::size_t cs_at = msg.find("numerics.cell_size_m <= ") + 24;
  bycs.cell_size = std::stod(msg.substr(cs_at));
  REQUIRE(refusal(specs, bycs).empty());
  // ... and the merge, which keeps the length and sum rho J L.
  const std::size_t rho_at = msg.find("density_kg_m3 = ") + 16;
  std::vector<SectionSpec> merged = {specs[0], specs[1], specs[2], specs[4]};
  merged[2].length = 100.01;
  merged[2].density = std::stod(msg.substr(rho_at));
  const std::vector<Section> a = make_sections(specs), b = make_sections(merged);
  const double inertia_a = a[2].spec.density * a[2].J * a[2].spec.length + a[3].spec.density * a[3].J * a[3].spec.length;
  const double inertia_b = b[2].spec.density * b[2].J * b[2].spec.length;
  REQUIRE(std::abs(inertia_b / inertia_a - 1) < 1e-5);  // 6 significant digits in the message
  REQUIRE(refusal(merged, cells(700)).empty());
  // Cell size requests and several short sections are named too.
  GridRequest coarse;
  coarse.cell_size = 5;
  std::vector<SectionSpec> two = specs;
  two.insert(two.begin() + 1, sec("saver sub", 0.5));
  const std::string m2 = refusal(two, coarse);
  REQUIRE(contains(m2, "section[1] (saver sub) is shorter than one cell") &&
          contains(m2, "also shorter than a cell: section[4] (crossover sub)") &&
          contains(m2, "numerics.cell_size_m = 5 (") && contains(m2, "request numerics.cell_size_m <= "));
  // The first section is merged into the second.
  const std::vector<SectionSpec> top_sub = {sec("top sub", 0.2), sec("pipe", 1000)};
  REQUIRE(contains(refusal(top_sub, cells(100)), "merge it into section[1] (pipe) with length_m = 1000.2"));
  // The observer's own resolution is named as such.
  GridRequest obs = cells(700);
  obs.table = "observer";
  obs.takes_cell_size = false;
  const std::string m3 = refusal(specs, obs);
  REQUIRE(contains(m3, "observer.cells = 700") && contains(m3, "request observer.cells >= ") &&
          !contains(m3, "cell_size_m <="));
}

static void warnings() {
  // The shipped Well B case: no warnings.
  const std::vector<SectionSpec> wellb = {sec("drill pipe", 2270, 0.146529, 0.123024), sec("collars", 230)};
  std::vector<Section> s = make_sections(wellb);
  REQUIRE(make_grid(s, cells(1000)).warnings.empty());
  // sample_s shorter than the requested step: the grid is 40x finer than asked.
  s = make_sections(wellb);
  Grid g = make_grid(s, cells(100, 1e-4));
  std::printf("warning: %s", g.warnings.c_str());
  REQUIRE(contains(g.warnings, "numerics: the grid has ") && contains(g.warnings, "times finer than requested"));
  REQUIRE(contains(g.warnings, "use sample_s >= "));
  // Both fixes it names silence it.
  const std::string w = g.warnings;
  const int n1 = std::stoi(w.substr(w.find("request numerics.cells = ") + 25));
  s = make_sections(wellb);
  g = make_grid(s, cells(n1, 1e-4));
  REQUIRE(g.warnings.empty() && g.steps_per_sample == 1);
  s = make_sections(wellb);
  REQUIRE(make_grid(s, cells(100, std::stod(w.substr(w.find("use sample_s >= ") + 16)))).warnings.empty());
  s = make_sections(wellb);
  g = make_grid(s, cells(100, 1e-4));
  REQUIRE(g.warnings.back() == '\n' && std::count(g.warnings.begin(), g.warnings.end(), '\n') == 1);
  // A modest sample adjustment (dt within 2x of the request) is no warning.
  s = make_sections(wellb);
  REQUIRE(make_grid(s, cells(100, 0.013)).warnings.empty());
  // The 2-cell section at 0.53 c: travel times of 10.47, 1.06 and 8.47
  // steps round to junctions 10, 12, 20 (c = sqrt(61e9/7850) for all).
  const double c = std::sqrt(61e9 / 7850), dt = 1e-3;
  const std::vector<SectionSpec> slow = {sec("a", 10.47 * c * dt), sec("short", 1.06 * c * dt), sec("b", 8.47 * c * dt)};
  s = make_sections(slow);
  g = make_grid(s, cells(20, 0.02));
  REQUIRE(s[1].cells == 2 && std::abs(s[1].c_eff / s[1].c - 0.53) < 1e-6);
  std::printf("warning: %s", g.warnings.c_str());
  REQUIRE(contains(g.warnings, "section[1] (short): its 2 cells carry the waves at 0.53 c"));
  REQUIRE(!contains(g.warnings, "section[0]") && !contains(g.warnings, "section[2]"));
}

int main() {
  random_strings();
  one_cm_sub();
  warnings();
  std::printf("grid checks passed\n");
  return 0;
}
