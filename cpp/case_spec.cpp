#include "case_spec.hpp"

#include "errors.hpp"

namespace drillcpp {

double CaseSpec::string_length() const {
  double L = 0;
  for (const SectionSpec& s : sections) L += s.length;
  return L;
}

void CaseSpec::validate() const {
  require_nonnegative("friction.mud_density_kg_m3", mud_density);
  require_positive("gravity_m_s2", gravity);
  require_nonnegative("friction.mu_static", mu_static);
  require_nonnegative("friction.mu_kinetic", mu_kinetic);
  if (mu_kinetic > mu_static)
    throw InputError("friction.mu_kinetic (" + fmt_num(mu_kinetic) + ") must not exceed mu_static (" +
                     fmt_num(mu_static) + ")");
  if (mu_static > 5) throw InputError("friction.mu_static = " + fmt_num(mu_static) + " is absurd (> 5)");
  require_positive("friction.omega_threshold_rad_s", omega_c);
  require_nonnegative("friction.viscous_damping_1_s", viscous_damping);
  require_positive("top_drive.inertia_kg_m2", top_drive.inertia);
  require_nonnegative("top_drive.kp_Nm_s_rad", top_drive.kp);
  require_nonnegative("top_drive.ki_Nm_rad", top_drive.ki);
  require_nonnegative("top_drive.setpoint_filter_s", top_drive.filter_s);
  require_nonnegative("bit.a1_N", bit.a1);
  require_nonnegative("bit.a2_Nm", bit.a2);
  require_positive("bit.omega_threshold_rad_s", bit.omega_c);
  if (wob.min_value() < 0) throw InputError("drilling.wob_kN must be >= 0, got " + fmt_num(wob.min_value() / 1e3));
  if (std::abs(rop.min_value()) > 1 || std::abs(rop.max_value()) > 1)
    throw InputError("drilling.rop: block velocity beyond 1 m/s (3600 m/h) is absurd");
  if (!std::isnan(bit_depth)) require_positive("drilling.bit_depth_m", bit_depth);
  if (!std::isnan(hole_depth)) require_positive("drilling.hole_depth_m", hole_depth);
  if (!std::isnan(bit_depth) && bit_depth + 1e-9 < string_length())
    throw InputError("drilling.bit_depth_m = " + fmt_num(bit_depth) + " is shallower than the string length " +
                     fmt_num(string_length()));
  if (!std::isnan(hole_depth) && hole_depth + 1e-9 < initial_bit_depth())
    throw InputError("drilling.hole_depth_m = " + fmt_num(hole_depth) + " is above the bit depth " +
                     fmt_num(initial_bit_depth()));
  require_positive("drilling.ssi_window_s", ssi_window_s);
  if (ssi_window_s > 3600) throw InputError("drilling.ssi_window_s = " + fmt_num(ssi_window_s) + " s is too long (max 3600 s)");
  if (std::isfinite(grid.sample_s) && grid.sample_s > 0 && ssi_window_s / grid.sample_s > 1e7)
    throw InputError("drilling.ssi_window_s spans more than 1e7 output samples; use a longer sample_s");
}

}  // namespace drillcpp
