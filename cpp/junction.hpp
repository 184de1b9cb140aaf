// Impedance junction between section a (above) and b (below), MODEL.md §7:
// omega and tau continuous. Given the incoming alpha_a and beta_b, returns the
// outgoing beta_a and alpha_b.
#pragma once

namespace drillcpp {

struct JunctionOut {
  double beta_a, alpha_b;
};

// Z = zeta_b / zeta_a.
inline JunctionOut junction(double Z, double alpha_a, double beta_b) {
  const double inv = 1.0 / (1.0 + Z);
  return {((1.0 - Z) * alpha_a + 2.0 * Z * beta_b) * inv, (2.0 * alpha_a - (1.0 - Z) * beta_b) * inv};
}

// Reflection and transmission of a downgoing velocity wave.
inline double junction_reflection(double Z) { return (1.0 - Z) / (1.0 + Z); }
inline double junction_transmission(double Z) { return 2.0 / (1.0 + Z); }

}  // namespace drillcpp
