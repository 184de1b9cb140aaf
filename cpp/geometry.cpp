#include "geometry.hpp"

#include <algorithm>
#include <cmath>

#include "errors.hpp"

namespace drillcpp {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxCells = 2000000;  // 2e6 cells: 1 mm cells on a 2 km string
constexpr double kMaxStepsPerSample = 1e7;  // bounds the work of one step call
}  // namespace

std::string section_field(std::size_t i, const SectionSpec& s) {
  return "section[" + std::to_string(i) + "]" + (s.name.empty() ? "" : " (" + s.name + ")");
}

void validate_section(std::size_t i, const SectionSpec& s) {
  const std::string f = section_field(i, s);
  require_positive(f + ".length_m", s.length);
  require_positive(f + ".od_m", s.od);
  require_nonnegative(f + ".id_m", s.id);
  if (!(s.id < s.od))
    throw InputError(f + ".id_m must be smaller than od_m (id " + fmt_num(s.id) + " >= od " + fmt_num(s.od) + ")");
  require_positive(f + ".shear_modulus_Pa", s.shear_modulus);
  require_positive(f + ".density_kg_m3", s.density);
  require_nonnegative(f + ".contact_radius_m", s.contact_radius);
  require_nonnegative(f + ".polar_moment_m4", s.polar_moment);
  require_nonnegative(f + ".area_m2", s.area);
  if (s.length > 1e6) throw InputError(f + ".length_m = " + fmt_num(s.length) + " is not a drill string (> 1000 km)");
  if (s.od > 10) throw InputError(f + ".od_m = " + fmt_num(s.od) + " m is absurd (> 10 m); the case is in SI units");
  if (s.density > 3e4) throw InputError(f + ".density_kg_m3 = " + fmt_num(s.density) + " is absurd (> 30000)");
  if (s.shear_modulus > 1e12 || s.shear_modulus < 1e6)
    throw InputError(f + ".shear_modulus_Pa = " + fmt_num(s.shear_modulus) + " is outside [1e6, 1e12] Pa");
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

Grid make_grid(std::vector<Section>& sections, const GridRequest& req) {
  Grid g;
  require_positive("numerics.sample_s", req.sample_s);
  if (req.sample_s > 3600) throw InputError("numerics.sample_s = " + fmt_num(req.sample_s) + " s is too long (max 3600 s)");
  if (req.cells != 0 && req.cell_size != 0)
    throw InputError("numerics: give either cells or cell_size_m, not both");
  for (const Section& s : sections) {
    g.length += s.spec.length;
    g.travel_time += s.travel_time();
  }
  double n_target;
  if (req.cell_size != 0) {
    require_positive("numerics.cell_size_m", req.cell_size);
    n_target = std::max(1.0, std::round(g.length / req.cell_size));
  } else {
    if (req.cells < 1) throw InputError("numerics.cells must be >= 1 (or give cell_size_m), got " + std::to_string(req.cells));
    n_target = req.cells;
  }
  if (n_target > kMaxCells)
    throw InputError("numerics: " + fmt_num(n_target) + " cells is absurd (max " + std::to_string(kMaxCells) + ")");
  double dt0 = g.travel_time / n_target;
  for (const Section& s : sections) dt0 = std::min(dt0, s.travel_time());  // every section >= 1 cell
  const double m = std::ceil(req.sample_s / dt0 * (1 - 1e-12));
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
  double cum = 0;
  std::int64_t prev = 0;
  int node = 0;
  for (Section& s : sections) {
    cum += s.travel_time();
    const std::int64_t upto = std::llround(cum / g.dt);
    s.cells = static_cast<int>(std::max<std::int64_t>(1, upto - prev));
    prev += s.cells;
    s.dx = s.spec.length / s.cells;
    s.c_eff = s.dx / g.dt;
    s.first_node = node;
    node += s.cells + 1;
  }
  g.nodes = node;
  return g;
}

}  // namespace drillcpp
