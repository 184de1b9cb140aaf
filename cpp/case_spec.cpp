#include "case_spec.hpp"

#include "../include/drillcpp.h"
#include "errors.hpp"
#include "observer_params.hpp"
#include "params.hpp"

namespace drillcpp {

double CaseSpec::string_length() const {
  double L = 0;
  for (const SectionSpec& s : sections) L += s.length;
  return L;
}

CaseSpec::CaseSpec() { apply_defaults(this, nullptr); }

// Weight of the string in air, N: the most weight a driller can put on the bit.
static double string_weight(const CaseSpec& c) {
  double w = 0;
  for (const SectionSpec& s : c.sections) {
    const double a = s.area > 0 ? s.area : 0.7853981633974483 * (s.od * s.od - s.id * s.id);
    w += s.density * a * s.length * c.gravity;
  }
  return w;
}

void CaseSpec::validate() const {
  check_case_params(*this);
  if (mu_kinetic > mu_static)
    throw InputError("friction.mu_kinetic (" + fmt_num(mu_kinetic) + ") must not exceed mu_static (" +
                     fmt_num(mu_static) + ")", "friction.mu_kinetic");
  const double weight = string_weight(*this);
  if (!sections.empty() && wob.max_value() > 0 && wob.max_value() > weight)
    throw InputError("drilling.wob_kN = " + fmt_num(wob.max_value() / 1e3) + " kN is beyond the weight of the string (" +
                     fmt_num(std::round(weight / 1e3)) + " kN in air): given in N, or in klbf (write wob_klbf)?",
                     "drilling.wob_kN");
  if (bit.model == BitModel::DepthOfCut && !axial.enabled)
    throw InputError("bit.model = \"depth-of-cut\" needs axial.enabled = true (the depth of cut follows the bit's axial "
                     "motion)", "bit.model");
  if (bit.model == BitModel::DepthOfCut && !bit.physical())
    throw InputError("bit.model = \"depth-of-cut\" needs bit.radius_m, specific_energy_Pa, mu_gamma, wear_flat_m and "
                     "contact_stress_Pa", "bit.model");
  validate_physical_bit();
  validate_formations();
  if (!std::isnan(bit_depth) && bit_depth + 1e-9 < string_length())
    throw InputError("drilling.bit_depth_m = " + fmt_num(bit_depth) + " is shallower than the string length " +
                     fmt_num(string_length()), "drilling.bit_depth_m");
  if (!std::isnan(hole_depth) && hole_depth + 1e-9 < initial_bit_depth())
    throw InputError("drilling.hole_depth_m = " + fmt_num(hole_depth) + " is above the bit depth " +
                     fmt_num(initial_bit_depth()), "drilling.hole_depth_m");
  if (std::isfinite(grid.sample_s) && grid.sample_s > 0 && ssi_window_s / grid.sample_s > 1e7)
    throw InputError("drilling.ssi_window_s spans more than 1e7 output samples; use a longer sample_s",
                     "drilling.ssi_window_s");
}

void CaseSpec::validate_physical_bit() const {
  const double phys[] = {bit.radius, bit.specific_energy, bit.mu_gamma, bit.wear_flat, bit.contact_stress};
  const int ids[] = {DRILLCPP_P_BIT_RADIUS, DRILLCPP_P_BIT_EPS, DRILLCPP_P_BIT_MU_GAMMA, DRILLCPP_P_BIT_WEAR_FLAT,
                     DRILLCPP_P_BIT_SIGMA};
  int given = 0, missing = -1;
  for (int k = 0; k < 5; ++k) {
    given += !std::isnan(phys[k]);
    if (std::isnan(phys[k]) && missing < 0) missing = ids[k];
  }
  if (given == 0 || given == 5 || (given == 1 && !std::isnan(bit.radius))) return;
  throw InputError("[bit] the physical parameters need radius_m, specific_energy_Pa, mu_gamma, wear_flat_m and "
                   "contact_stress_Pa (or radius_m alone, a bit size for an observer)",
                   field_name(*find_row(kCase, missing)));
}

void CaseSpec::validate_for_simulator() const {
  if (!std::isnan(bit.radius) && !bit.physical())
    throw InputError("[bit] radius_m alone serves an observer (it estimates a1 and a2); a simulator needs the bit law: "
                     "the physical parameters need radius_m, specific_energy_Pa, mu_gamma, wear_flat_m and "
                     "contact_stress_Pa (or give a1_N and a2_Nm instead of radius_m)",
                     "bit.specific_energy_Pa");
}

void CaseSpec::validate_formations() const {
  validate_formations_values();
  if (!formations.empty() && !bit.physical())
    throw InputError("bit.formations needs the physical bit (radius_m, specific_energy_Pa, mu_gamma, wear_flat_m, "
                     "contact_stress_Pa): a layer changes the rock, a1 and a2 follow from it", "bit.formations");
}

void CaseSpec::validate_formations_values() const {
  const KeyRow& eps = *find_row(kCase, DRILLCPP_P_BIT_EPS);
  const KeyRow& sigma = *find_row(kCase, DRILLCPP_P_BIT_SIGMA);
  // Those rows let 0 and NaN pass ("not set"); a layer must give both.
  const auto given = [](const KeyRow& r, double v, const std::string& w) {
    if (!std::isfinite(v) || (v == 0 && (r.flags & kOpenLo)))
      throw InputError(w + " = " + fmt_num(v) + " " + r.unit + " must be a finite number" +
                       ((r.flags & kOpenLo) ? " > 0" : " >= 0"));
    check_si(r, v, w);
  };
  for (std::size_t i = 0; i < formations.size(); ++i) {
    const Formation& f = formations[i];
    const std::string w = "bit.formations[" + std::to_string(i) + "]";
    if (!std::isfinite(f.top_md)) throw InputError(w + " top_md_m = " + fmt_num(f.top_md) + " must be finite");
    if (f.top_md < 0)
      throw InputError(w + " top_md_m = " + fmt_num(f.top_md) +
                       " m must be >= 0 (a measured depth below the rotary table; a TVD or elevation?)");
    if (i > 0 && !(f.top_md > formations[i - 1].top_md))
      throw InputError(w + " top_md_m = " + fmt_num(f.top_md) + " must be deeper than the layer above (" +
                       fmt_num(formations[i - 1].top_md) + "): tops strictly increasing");
    given(eps, f.specific_energy, w + " specific_energy_Pa");
    given(sigma, f.contact_stress, w + " contact_stress_Pa");
  }
}

void validate_case(const CaseSpec& spec, const ObserverParams& obs) {
  for (std::size_t i = 0; i < spec.sections.size(); ++i) validate_section(i, spec.sections[i]);
  spec.validate();
  obs.validate();
}

}  // namespace drillcpp
