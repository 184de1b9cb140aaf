#include "bit.hpp"

#include <algorithm>
#include <cmath>

namespace drillcpp {

BitState solve_bit(const BitParams& p, double alpha, double zeta, double v, bool on_bottom) {
  if (!on_bottom) return {alpha, 0.0, false};
  v = std::max(v, 0.0);
  const double held = zeta * alpha;  // bit torque that stops the bit this step
  const double limit = p.a2 + p.a1 * v / p.omega_c;
  if (std::abs(held) <= limit) return {0.0, held, true};
  if (held < 0) return {alpha + limit / zeta, -limit, false};  // backward: law at -omega_c
  // Forward: zeta w^2 - (zeta alpha - a2) w + a1 v = 0, larger root.
  const double b = held - p.a2;
  const double disc = b * b - 4.0 * zeta * p.a1 * v;
  if (disc >= 0) {
    const double w = (b + std::sqrt(disc)) / (2.0 * zeta);
    if (w > p.omega_c) return {w, zeta * (alpha - w), false};
  }
  return {alpha - limit / zeta, limit, false};
}

double bit_a1(double radius, double eps) { return 3.14159265358979323846 * radius * radius * eps; }
double bit_a2(double radius, double mu, double gamma, double l, double sigma) {
  return mu * gamma * radius * radius * l * sigma;
}

}  // namespace drillcpp
