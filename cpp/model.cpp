#include "model.hpp"

#include <algorithm>
#include <cmath>

#include "errors.hpp"

namespace drillcpp {

Model build_model(const CaseSpec& spec) { return build_model(spec, spec.grid); }

Model build_model(const CaseSpec& spec, const GridRequest& grid) {
  spec.validate();
  Model m;
  m.sections = make_sections(spec.sections);
  m.grid = make_grid(m.sections, grid);
  m.survey = Survey(spec.survey_md, spec.survey_inc, spec.survey_azi);
  const double L = spec.string_length();
  const double md_top = spec.initial_bit_depth() - L;
  const double tol = 1e-6 * std::max(1.0, L);
  if (m.survey.md_first() > md_top + tol || m.survey.md_last() < md_top + L - tol)
    throw InputError("survey: stations cover MD " + fmt_num(m.survey.md_first()) + " to " +
                     fmt_num(m.survey.md_last()) + " m but the string spans " + fmt_num(md_top) + " to " +
                     fmt_num(md_top + L) + " m");
  m.normal_force = spec.normal_force;
  m.nf = NormalForce(m.sections, m.survey, md_top, spec.normal_force, spec.mud_density, spec.gravity);
  m.wave = WaveCoefficients(m.sections, m.grid, spec.viscous_damping, spec.omega_c);
  m.static_hook_load = m.nf.tension()[0];
  if (spec.axial.enabled) {
    m.axial = true;
    m.axial_sections = axial_sections(m.sections, m.axial_grid, m.grid.dt);
    m.axial_wave = WaveCoefficients(m.axial_sections, m.axial_grid, spec.axial.damping, 0.0);
  }
  for (const Section& s : m.sections)
    m.weight_in_mud += s.A * s.spec.length * (s.spec.density - spec.mud_density) * spec.gravity;
  m.mu_static = spec.mu_static;
  m.mu_kinetic = spec.mu_kinetic;
  m.omega_c = spec.omega_c;
  m.viscous_damping = spec.viscous_damping;
  m.top_drive = spec.top_drive;
  m.bit = with_coefficients(spec.bit);
  m.formations = spec.formations;
  m.axial_params = spec.axial;
  m.setpoint = spec.setpoint;
  m.torque = spec.torque;
  m.rop = spec.rop;
  m.wob = spec.wob;
  m.initial_bit_depth = spec.initial_bit_depth();
  m.hole_depth = spec.hole_depth;
  m.ssi_window_s = spec.ssi_window_s;
  return m;
}

namespace {
// Trapezoidal quadrature on the node grid from the bit up: cell(s, k) is
// the load of the cell between nodes k - 1 and k of section s, node(k,
// below) sees the load below node k (each section's top node last).
template <class Cell, class Node>
double from_bit(const std::vector<Section>& sections, Cell cell, Node node) {
  double below = 0;
  for (auto s = sections.rbegin(); s != sections.rend(); ++s)
    for (int j = s->cells; j >= 0; --j) {
      const int k = s->first_node + j;
      node(k, below);
      if (j > 0) below += cell(*s, k, below);
    }
  return below;
}
}  // namespace

ContactTorque contact_torque(const std::vector<Section>& sections, const Eigen::ArrayXd& fn) {
  // Torque integrated from the bit up; the twist of each cell from the torque at its middle.
  double twist = 0;
  const double torque = from_bit(
      sections,
      [&](const Section& s, int k, double torque) {
        const double JG = s.J * s.spec.shear_modulus, dT = 0.5 * s.dx * s.r_o * (fn[k] + fn[k - 1]);
        twist += s.dx * (torque + 0.5 * dT) / JG;
        return dT;
      },
      [](int, double) {});
  return {torque, twist};
}

double string_load(const Model& m, const Eigen::ArrayXd& fn, double mu_k, double omega, Eigen::ArrayXd& below) {
  const double w = std::abs(omega);
  return from_bit(
      m.sections,
      [&](const Section& s, int k, double) {
        const double drag = m.viscous_damping * s.inertia_per_length() * w;  // N m per m
        return 0.5 * s.dx * (mu_k * s.r_o * (fn[k] + fn[k - 1]) + 2.0 * drag);
      },
      [&](int k, double b) { below[k] = b; });
}

}  // namespace drillcpp
