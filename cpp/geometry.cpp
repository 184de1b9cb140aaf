#include "geometry.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "errors.hpp"
#include "params.hpp"

namespace drillcpp {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxCells = 2000000;  // 2e6 cells: 1 mm cells on a 2 km string
constexpr double kMinStringLength = 1.0;  // m: the shortest string make_grid accepts
constexpr double kMaxStepsPerSample = 1e7;  // bounds the work of one step call
}  // namespace

std::string section_field(std::size_t i, const SectionSpec& s) {
  return "section[" + std::to_string(i) + "]" + (s.name.empty() ? "" : " (" + s.name + ")");
}

void validate_section(std::size_t i, const SectionSpec& s) {
  check_section_params(i, s);
  if (!(s.id < s.od))
    throw InputError(section_field(i, s) + ".id_m must be smaller than od_m (id " + fmt_num(s.id) + " >= od " +
                     fmt_num(s.od) + ")");
}

std::vector<Section> make_sections(const std::vector<SectionSpec>& specs) {
  if (specs.empty()) throw InputError("section: the string needs at least one section");
  std::vector<Section> out;
  double x = 0;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const SectionSpec& s = specs[i];
    validate_section(i, s);
    Section sec;
    sec.spec = s;
    sec.J = s.polar_moment > 0 ? s.polar_moment : kPi * (std::pow(s.od, 4) - std::pow(s.id, 4)) / 32.0;
    sec.A = s.area > 0 ? s.area : kPi * (s.od * s.od - s.id * s.id) / 4.0;
    sec.r_o = s.contact_radius > 0 ? s.contact_radius : s.od / 2.0;
    sec.c = std::sqrt(s.shear_modulus / s.density);
    sec.zeta = sec.J * std::sqrt(s.shear_modulus * s.density);
    sec.x_top = x;
    x += s.length;
    out.push_back(sec);
  }
  return out;
}

namespace {

// v to `digits` significant digits, rounded down (dir < 0) or up (dir > 0).
std::string fmt_sig(double v, int digits = 3, int dir = 0) {
  if (v > 0 && std::isfinite(v) && dir != 0) {
    const double scale = std::pow(10.0, digits - 1 - std::floor(std::log10(v)));
    v = (dir < 0 ? std::floor(v * scale * (1 + 1e-12)) : std::ceil(v * scale * (1 - 1e-12))) / scale;
  }
  std::ostringstream os;
  os.precision(digits);
  os << v;
  return os.str();
}

std::string requested(const GridRequest& req, double n_target) {
  return req.cell_size != 0 ? req.table + ".cell_size_m = " + fmt_num(req.cell_size) + " (" + fmt_num(n_target) + " cells)"
                            : req.table + ".cells = " + fmt_num(n_target);
}

// The resolution at which a section of travel time t gets at least `steps`
// steps: cells >= N = ceil(steps T / t) gives dt <= T / N <= t / steps (the
// sample_s adjustment only shrinks dt); cell_size_m <= L / N gives round(L / cs) >= N.
// Returns ", or request ..." or, past the cell limit, a note why none helps.
std::string resolution_fix(const GridRequest& req, const Grid& g, double t, double steps) {
  const double n = std::ceil(steps * g.travel_time / t * (1 - 1e-12));
  if (n > kMaxCells)
    return " (a finer grid cannot fix it: it would need " + fmt_sig(n, 3, 1) + " cells, max " +
           std::to_string(kMaxCells) + ")";
  const std::string cells = req.table + ".cells >= " + fmt_num(n);
  if (!req.takes_cell_size) return ", or request " + cells;
  const std::string size = req.table + ".cell_size_m <= " + fmt_sig(g.length / n, 3, -1);
  return ", or request " + (req.cell_size != 0 ? size + " (or " + cells + ")" : cells + " (or " + size + ")");
}

}  // namespace

int assign_cells(std::vector<Section>& sections, double dt) {
  double cum = 0;
  std::int64_t prev = 0;
  int node = 0;
  for (Section& s : sections) {
    cum += s.travel_time();
    const std::int64_t upto = std::llround(cum / dt);
    s.cells = static_cast<int>(std::max<std::int64_t>(1, upto - prev));  // >= 1 already since t_i >= dt (docs/NUMERICS.md)
    prev += s.cells;
    s.dx = s.spec.length / s.cells;
    s.c_eff = s.dx / dt;
    s.first_node = node;
    node += s.cells + 1;
  }
  return node;
}

std::vector<Section> axial_sections(const std::vector<Section>& torsional, Grid& axial, double dt) {
  std::vector<Section> out = torsional;
  axial = Grid{};
  for (Section& s : out) {
    const double E = s.spec.youngs_modulus > 0 ? s.spec.youngs_modulus : SectionSpec().youngs_modulus;
    s.spec.shear_modulus = E;  // (J, G) -> (A, E)
    s.J = s.A;
    s.c = std::sqrt(E / s.spec.density);
    s.zeta = s.A * std::sqrt(E * s.spec.density);
    s.r_o = 0;  // no axial side friction (docs/NUMERICS.md "Axial waves")
    axial.length += s.spec.length;
    axial.travel_time += s.travel_time();
  }
  axial.dt = axial.dt_requested = dt;
  axial.nodes = assign_cells(out, dt);
  return out;
}

Grid make_grid(std::vector<Section>& sections, const GridRequest& req) {
  Grid g;
  require_positive("numerics.sample_s", req.sample_s);
  if (req.sample_s > 3600) throw InputError("numerics.sample_s = " + fmt_num(req.sample_s) + " s is too long (max 3600 s)");
  for (const Section& s : sections) {
    g.length += s.spec.length;
    g.travel_time += s.travel_time();
  }
  double n_target;
  if (req.cell_size != 0) {
    require_positive(req.table + ".cell_size_m", req.cell_size);
    n_target = std::max(1.0, std::round(g.length / req.cell_size));
  } else {
    if (req.cells < 1)
      throw InputError(req.table + ".cells must be >= 1 (or give cell_size_m), got " + std::to_string(req.cells),
                       req.table + ".cells");
    n_target = req.cells;
  }
  if (n_target > kMaxCells)
    throw InputError(req.table + ": " + fmt_num(n_target) + " cells is absurd (max " + std::to_string(kMaxCells) + ")");
  // A string too short to be a drill string makes a step so small that the
  // checks below would blame sample_s: say what is wrong (length_ft = 1e-300).
  if (g.length < kMinStringLength) {
    std::size_t longest = 0;
    for (std::size_t i = 1; i < sections.size(); ++i)
      if (sections[i].spec.length > sections[longest].spec.length) longest = i;
    throw InputError(section_field(longest, sections[longest].spec) + ".length_m = " +
                     fmt_num(sections[longest].spec.length) + " m: the string is " + fmt_num(g.length) +
                     " m long in all, shorter than any drill string (" + fmt_num(kMinStringLength) +
                     " m at least); a length in another unit?");
  }
  // dt from the requested resolution, then shrunk so that sample_s is a whole
  // number of steps (dt_requested / 2 < dt <= dt_requested unless sample_s < dt_requested).
  g.dt_requested = g.travel_time / n_target;
  const double m = std::ceil(req.sample_s / g.dt_requested * (1 - 1e-12));
  if (m * g.travel_time / req.sample_s > kMaxCells)
    throw InputError("numerics: sample_s = " + fmt_num(req.sample_s) + " s with this resolution needs " +
                     fmt_num(m * g.travel_time / req.sample_s) + " cells (max " + std::to_string(kMaxCells) +
                     "); use fewer cells or a longer sample_s");
  if (m > kMaxStepsPerSample)
    throw InputError("numerics: sample_s = " + fmt_num(req.sample_s) + " s needs " + fmt_num(m) +
                     " internal steps per output sample (max " + fmt_num(kMaxStepsPerSample) +
                     "); use a shorter sample_s or fewer cells");
  g.steps_per_sample = static_cast<std::int64_t>(m);
  g.dt = req.sample_s / m;

  // A section the wave crosses in less than one step cannot get a cell without
  // shrinking dt for the whole string (the old behaviour: a 1 cm sub turned 700
  // cells into 250 000). Refuse it and say how to fix the case.
  std::vector<std::size_t> short_ones;
  double t_min = INFINITY;
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const double t = sections[i].travel_time();
    t_min = std::min(t_min, t);
    if (t < g.dt * (1 - 1e-9)) short_ones.push_back(i);
  }
  if (!short_ones.empty()) {
    const std::size_t i = short_ones.front();
    const Section& s = sections[i];
    std::string msg = section_field(i, s.spec) + " is shorter than one cell: its length is " + fmt_sig(s.spec.length, 4) +
                      " m but a cell there is " + fmt_sig(s.c * g.dt, 3) + " m at the requested resolution (" +
                      requested(req, n_target) + ", dt = " + fmt_sig(g.dt, 3) +
                      " s); every section needs at least one cell and giving it one would shrink the step for the "
                      "whole string (to " + fmt_num(std::ceil(g.travel_time / s.travel_time())) + " cells or more)";
    if (short_ones.size() > 1) {
      msg += "; also shorter than a cell:";
      for (std::size_t k = 1; k < short_ones.size(); ++k)
        msg += std::string(k > 1 ? "," : "") + " " + section_field(short_ones[k], sections[short_ones[k]].spec);
    }
    msg += ". Fix: ";
    if (sections.size() > 1) {
      // Merge into the neighbour of closest impedance: the merged section keeps
      // the neighbour's cross-section and G, the total length, and the
      // rotational inertia (rho J L summed), through its density.
      std::size_t nb = i == 0 ? 1 : i - 1;
      if (i > 0 && i + 1 < sections.size() &&
          std::abs(std::log(sections[i + 1].zeta / s.zeta)) < std::abs(std::log(sections[i - 1].zeta / s.zeta)))
        nb = i + 1;
      const Section& n = sections[nb];
      const double L = n.spec.length + s.spec.length;
      const double rho = (n.spec.density * n.J * n.spec.length + s.spec.density * s.J * s.spec.length) / (n.J * L);
      msg += "merge it into " + section_field(nb, n.spec) + " with length_m = " + fmt_num(L) + " and density_kg_m3 = " +
             fmt_sig(rho, 6) + " (a merged section keeps the total length and, through its density, rho*J*L: the "
             "rotational inertia; the wave speed and impedance change with rho)";
    }
    const std::string fix = resolution_fix(req, g, t_min, 1.0);
    msg += (sections.size() > 1 || fix[0] != ',' ? fix : fix.substr(5)) + ".";  // one section is never short
    throw InputError(msg);
  }

  g.nodes = assign_cells(sections, g.dt);

  const double cells = static_cast<double>(g.nodes) - static_cast<double>(sections.size());
  if (g.dt < 0.5 * g.dt_requested)
    g.warnings += req.table + ": the grid has " + fmt_num(cells) + " cells, " + fmt_sig(g.dt_requested / g.dt, 3) +
                  " times finer than requested (" + requested(req, n_target) + ") and as many times slower, because "
                  "sample_s = " + fmt_num(req.sample_s) + " s must be a whole number of steps and is shorter than the "
                  "requested step " + fmt_sig(g.dt_requested, 3) + " s; use sample_s >= " + fmt_sig(g.dt_requested, 3, 1) +
                  " s, or request " + req.table + ".cells = " +
                  fmt_num(std::floor(g.travel_time / req.sample_s * (1 + 1e-12))) +
                  " (one step per sample) to make the resolution deliberate\n";
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const Section& s = sections[i];
    const double ratio = s.c_eff / s.c;
    if (std::abs(ratio - 1) > kMaxSpeedDistortion)
      g.warnings += section_field(i, s.spec) + ": its " + std::to_string(s.cells) + (s.cells > 1 ? " cells carry" : " cell carries") +
                    " the waves at " + fmt_sig(ratio, 3) + " c (|c_eff/c - 1| > " + fmt_num(kMaxSpeedDistortion) +
                    ": the wave crosses it in " + fmt_sig(s.travel_time() / g.dt, 3) +
                    " steps, 5 guarantee the bound); merge it into a neighbour section" +
                    resolution_fix(req, g, s.travel_time(), 5.0) + "\n";
  }
  return g;
}

// Torque at the bit per unit torque at a held top, for harmonic motion at w:
// across a section of impedance z and travel time t, with W = i omega-hat (real),
// W' = W cos(w t) + (T/z) sin(w t), T' = T cos(w t) - z W sin(w t).
static double bit_torque(const std::vector<Section>& sections, double w) {
  double W = 0, T = 1;
  for (const Section& s : sections) {
    const double c = std::cos(w * s.travel_time()), sn = std::sin(w * s.travel_time());
    const double W2 = W * c + T * sn / s.zeta;
    T = T * c - s.zeta * W * sn;
    W = W2;
  }
  return T;
}

double first_mode_omega(const std::vector<Section>& sections) {
  double total = 0;
  for (const Section& s : sections) total += s.travel_time();
  if (!(total > 0)) return 0;
  // Scan in steps of 1/200 of a uniform string's quarter-wave mode, then bisect.
  const double step = 0.005 * 1.5707963267948966 / total;
  double lo = 0;
  for (int i = 1; i <= 400000; ++i) {
    const double w = i * step;
    if (bit_torque(sections, w) <= 0) {
      double hi = w;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (bit_torque(sections, mid) > 0 ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    }
    lo = w;
  }
  return 0;
}

}  // namespace drillcpp
