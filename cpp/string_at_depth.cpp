#include "string_at_depth.hpp"

#include <algorithm>
#include <cmath>

#include "errors.hpp"
#include "model.hpp"

namespace drillcpp {

namespace {
constexpr double kCellM = 1.0;  // node spacing of the loads' quadrature (the case's grid resolution does not matter here)
}

namespace {
const CaseSpec& validated(const CaseSpec& spec) {
  spec.validate();
  return spec;
}
}  // namespace

StringAtDepth::StringAtDepth(const CaseSpec& spec)
    : specs_(validated(spec).sections),
      survey_(spec.survey_md, spec.survey_inc, spec.survey_azi),
      model_(spec.normal_force),
      md_top_(spec.initial_bit_depth() - spec.string_length()),
      mud_density_(spec.mud_density),
      gravity_(spec.gravity),
      viscous_damping_(spec.viscous_damping),
      below_top_(spec.string_length() - spec.sections.front().length),
      case_bit_depth_(spec.initial_bit_depth()),
      cell_m_(kCellM) {}

void StringAtDepth::check_depth(double bit_depth) const {
  if (!std::isfinite(bit_depth) || bit_depth <= min_bit_depth())
    throw InputError("string at depth: bit_depth = " + fmt_num(bit_depth) + " m leaves no room for the top section " +
                     "(the sections below it reach " + fmt_num(below_top_) + " m below the top at MD " +
                     fmt_num(md_top_) + " m)", "bit_depth");
  if (bit_depth > survey_.md_last() + 1e-6 * std::max(1.0, bit_depth))
    throw InputError("string at depth: bit_depth = " + fmt_num(bit_depth) + " m is beyond the survey's last station (" +
                     fmt_num(survey_.md_last()) + " m MD)", "bit_depth");
}

CaseSpec spec_at_depth(const CaseSpec& spec, double bit_depth) {
  StringAtDepth(spec).check_depth(bit_depth);
  CaseSpec out = spec;
  out.sections.front().length += bit_depth - spec.initial_bit_depth();
  out.bit_depth = bit_depth;
  if (std::isfinite(out.hole_depth)) out.hole_depth = std::max(out.hole_depth, bit_depth);
  out.validate();
  return out;
}

StringLoads StringAtDepth::at(double bit_depth, double wob, double mu_axial) const {
  check_depth(bit_depth);
  if (!std::isfinite(wob) || wob < 0) throw InputError("string at depth: wob = " + fmt_num(wob) + " N must be >= 0", "wob");
  if (!std::isfinite(mu_axial) || mu_axial < 0 || mu_axial > 1)
    throw InputError("string at depth: mu_axial = " + fmt_num(mu_axial) + " must be in [0, 1]", "mu_axial");
  std::vector<SectionSpec> specs = specs_;
  specs.front().length = bit_depth - md_top_ - below_top_;
  std::vector<Section> sections = make_sections(specs);
  int node = 0;
  for (Section& s : sections) {  // nodes at about cell_m_ (the section's end nodes its own, as on the grid)
    s.cells = std::max(1, static_cast<int>(std::ceil(s.spec.length / cell_m_)));
    s.dx = s.spec.length / s.cells;
    s.first_node = node;
    node += s.cells + 1;
  }
  NormalForce nf(sections, survey_, md_top_, model_, mud_density_, gravity_);
  StringLoads out;
  out.length = bit_depth - md_top_;
  out.hanging = nf.top_tension(0.0, 0.0) - wob;
  if (out.hanging < 0)
    throw InputError("string at depth: wob = " + fmt_num(wob) + " N exceeds the string's hanging weight " +
                     fmt_num(out.hanging + wob) + " N at that depth (kN or tonnes given as N?)", "wob");
  nf.update(wob);
  out.torque_per_mu = contact_torque(sections, nf.force()).torque;
  for (const Section& s : sections) out.drag_per_rad_s += viscous_damping_ * s.spec.density * s.J * s.spec.length;
  out.pick_up = nf.top_tension(wob, mu_axial);
  out.slack_off = nf.top_tension(wob, -mu_axial);
  return out;
}

}  // namespace drillcpp
