// Bit boundary (MODEL.md §8). Off bottom the bit is free, tau_b = 0. On bottom
// the torsional bit-rock law tau_b = a1 v_b / omega_b + a2 g(omega_b), read
// Coulomb-like for the frictional part and regularised below omega_c, is
// solved implicitly with the incoming invariant alpha(L) every step.
#pragma once
#include <cmath>

namespace drillcpp {

enum class BitModel { Rate = 0, DepthOfCut = 1 };

// The [bit] rows of the parameter table (cpp/params.def): the constructor
// (params.cpp) gives every member the table's default; none is written here.
struct BitParams {
  // The table's defaults, worked out once (params.cpp: a copy of a constant
  // static, so a BitParams made per internal step costs a copy, not a walk
  // through the table).
  BitParams();
  struct Blank {};  // every member 0 or NaN: what the table's defaults are written over
  explicit BitParams(Blank)
      : a1(0), a2(0), omega_c(0), model(BitModel::Rate), radius(NAN), specific_energy(NAN), mu_gamma(NAN),
        wear_flat(NAN), contact_stress(NAN), blades(0), cutting_ratio(0) {}
  // The rate law alone (the observer's model, tests); the rest from the table.
  BitParams(double a1, double a2, double omega_c);
  double a1;        // N       (cutting: a1 = pi a^2 eps)
  double a2;        // N m     (wear-flat friction: a2 = mu gamma a^2 l sigma)
  double omega_c;   // rad/s   regularisation threshold of (18)
  // The physical bit (NaN: not given) and the depth-of-cut law (MODEL.md §12).
  BitModel model;
  double radius, specific_energy, mu_gamma, wear_flat, contact_stress;  // m, Pa, -, m, Pa
  int blades;
  double cutting_ratio;  // zeta of W_c = a zeta eps d
  // All five physical values given.
  bool physical() const {
    return !std::isnan(radius) && !std::isnan(specific_energy) && !std::isnan(mu_gamma) && !std::isnan(wear_flat) &&
           !std::isnan(contact_stress);
  }
};

// The torsional rate law with these coefficients and threshold, the rest as
// BitParams' defaults (named, not positional: the observer's model bit).
inline BitParams rate_law(double a1, double a2, double omega_c) {
  BitParams p;
  p.a1 = a1;
  p.a2 = a2;
  p.omega_c = omega_c;
  return p;
}

// A rock layer (MODEL.md §8 "Formations"): from measured depth top_md (m)
// down to the next layer's top, the rock has this intrinsic specific energy
// eps (Pa) and contact stress sigma (Pa) in place of the bit's own.
struct Formation {
  double top_md, specific_energy, contact_stress;
};

struct BitState {
  double omega, tau;
  bool stuck;
};

// Bit speed and torque for incoming alpha, impedance zeta, block velocity v
// (m/s, >= 0 used), on/off bottom and the bit speed of the previous step
// (which picks the branch where the law allows two). The outgoing beta is
// alpha - 2 tau/zeta.
BitState solve_bit(const BitParams& p, double alpha, double zeta, double v, bool on_bottom, double prev_omega);

class WaveSolver;
// Solves the bit boundary of a wave solver after its transport step: reads the
// incoming alpha(L), writes the outgoing beta(L) = alpha - 2 tau / zeta.
BitState apply_bit(WaveSolver& ws, const BitParams& p, double v, bool on_bottom, double prev_omega);

// a1 and a2 from bit and rock data: radius a (m), intrinsic specific energy
// eps (Pa), bit friction mu, blade/contact factor gamma, wear-flat length l (m)
// and contact stress sigma (Pa).
double bit_a1(double radius, double specific_energy);
// p with a1, a2 computed from the physical bit when it is given and a1 = a2 = 0
// (the C setters; the case-file loader computes them itself).
BitParams with_coefficients(const BitParams& p);
double bit_a2(double radius, double mu, double gamma, double wear_flat, double contact_stress);
// The physical bit p in the rock of layer f: its eps and sigma, a1 and a2 from them.
BitParams in_formation(const BitParams& p, const Formation& f);

}  // namespace drillcpp
