#include "survey.hpp"

#include <algorithm>
#include <cmath>

#include "errors.hpp"

namespace drillcpp {

namespace {
constexpr double kPi = 3.14159265358979323846;

Vec3 unit_tangent(double inc, double azi) {
  return {std::sin(inc) * std::cos(azi), std::sin(inc) * std::sin(azi), std::cos(inc)};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
}  // namespace

Survey::Survey(std::vector<double> md, std::vector<double> inc, std::vector<double> azi)
    : md_(std::move(md)), inc_(std::move(inc)), azi_(std::move(azi)) {
  if (md_.size() != inc_.size() || md_.size() != azi_.size())
    throw InputError("survey: md, inclination and azimuth must have the same length (" + std::to_string(md_.size()) +
                     ", " + std::to_string(inc_.size()) + ", " + std::to_string(azi_.size()) + ")");
  if (md_.size() < 2) throw InputError("survey: needs at least two stations, got " + std::to_string(md_.size()));
  for (std::size_t i = 0; i < md_.size(); ++i) {
    const std::string k = "[" + std::to_string(i) + "]";
    require_finite("survey.md_m" + k, md_[i]);
    require_finite("survey.inclination" + k, inc_[i]);
    require_finite("survey.azimuth" + k, azi_[i]);
    if (i > 0 && !(md_[i] > md_[i - 1]))
      throw InputError("survey.md_m must be strictly increasing (md_m" + k + " = " + fmt_num(md_[i]) + " after " +
                       fmt_num(md_[i - 1]) + ")");
    if (inc_[i] < 0 || inc_[i] > kPi + 1e-12)
      throw InputError("survey.inclination" + k + " = " + fmt_num(inc_[i] * 180 / kPi) +
                       " deg is outside [0, 180] deg");
    t_.push_back(unit_tangent(inc_[i], azi_[i]));
  }
  for (std::size_t i = 0; i + 1 < md_.size(); ++i)
    dogleg_.push_back(std::acos(std::clamp(dot(t_[i], t_[i + 1]), -1.0, 1.0)));
}

void Survey::tangent(double md, Vec3& t, Vec3& dt) const {
  const std::size_t n = md_.size();
  if (md >= md_[n - 1] || md <= md_[0]) {
    t = md >= md_[n - 1] ? t_[n - 1] : t_[0];
    dt = {0, 0, 0};
    return;
  }
  const std::size_t i = std::upper_bound(md_.begin(), md_.end(), md) - md_.begin() - 1;
  const double len = md_[i + 1] - md_[i];
  const double s = (md - md_[i]) / len;
  const double b = dogleg_[i];
  if (b < 1e-9) {  // straight: linear blend is exact to O(b^2)
    for (int k = 0; k < 3; ++k) t[k] = t_[i][k] + s * (t_[i + 1][k] - t_[i][k]);
    const double nrm = std::sqrt(dot(t, t));
    for (int k = 0; k < 3; ++k) { t[k] /= nrm; dt[k] = (t_[i + 1][k] - t_[i][k]) / len; }
    return;
  }
  // Minimum curvature: the tangent turns at a constant rate on a great circle.
  const double sb = std::sin(b);
  const double w1 = std::sin((1 - s) * b) / sb, w2 = std::sin(s * b) / sb;
  const double d1 = -b * std::cos((1 - s) * b) / sb / len, d2 = b * std::cos(s * b) / sb / len;
  for (int k = 0; k < 3; ++k) {
    t[k] = w1 * t_[i][k] + w2 * t_[i + 1][k];
    dt[k] = d1 * t_[i][k] + d2 * t_[i + 1][k];
  }
}

NormalForce::NormalForce(const std::vector<Section>& sections, const Survey& survey, double md_top,
                         NormalForceModel model, double mud_density, double gravity)
    : model_(model) {
  const int n = sections.back().last_node() + 1;
  md_.resize(n); wb_.resize(n); cos_inc_.resize(n); inc_.resize(n); fn_.resize(n); tension_.resize(n); t0_.resize(n);
  gperp_.resize(n, 3); dt_.resize(n, 3);
  for (const Section& s : sections) {
    const double wb = gravity * s.A * (s.spec.density - mud_density);
    for (int j = 0; j <= s.cells; ++j) {
      const int k = s.first_node + j;
      md_[k] = md_top + s.x_top + j * s.dx;
      Vec3 t, d;
      survey.tangent(md_[k], t, d);
      wb_[k] = wb;
      cos_inc_[k] = t[2];
      inc_[k] = std::acos(std::clamp(t[2], -1.0, 1.0));
      for (int c = 0; c < 3; ++c) {
        gperp_(k, c) = (c == 2 ? 1.0 : 0.0) - t[2] * t[c];  // z-hat minus its axial part
        dt_(k, c) = d[c];
      }
    }
  }
  t0_[n - 1] = 0.0;  // effective tension from the bit up: T(x) = int_x^L w_b cos(inc) - WOB
  for (int k = n - 2; k >= 0; --k)
    t0_[k] = t0_[k + 1] + 0.5 * (md_[k + 1] - md_[k]) * (wb_[k] * cos_inc_[k] + wb_[k + 1] * cos_inc_[k + 1]);
  update(0.0);
}

void NormalForce::update(double wob) {
  tension_ = t0_ - wob;
  for (Eigen::Index k = 0; k < md_.size(); ++k) fn_[k] = force_at(k, wob);
}

void NormalForce::force_range(double wob, Eigen::Index lo, Eigen::Index len, double* out) const {
  for (Eigen::Index j = 0; j < len; ++j) out[j] = force_at(lo + j, wob);
}

// |w_b g_perp + T dt/ds|: weight across the axis and the tension pulling the
// string against the curve (soft string); weight alone when weight-only.
double NormalForce::force_at(Eigen::Index k, double wob) const { return force_at_tension(k, t0_[k] - wob); }

double NormalForce::force_at_tension(Eigen::Index k, double T) const {
  if (model_ != NormalForceModel::SoftString) T = 0.0;
  double s2 = 0;
  for (int c = 0; c < 3; ++c) {
    const double f = wb_[k] * gperp_(k, c) + T * dt_(k, c);
    s2 += f * f;
  }
  return std::sqrt(s2);
}

double NormalForce::top_tension(double wob, double mu_axial) const {
  const Eigen::Index n = md_.size();
  double T = -wob;  // at the bit
  for (Eigen::Index k = n - 1; k > 0; --k) {
    const double ds = md_[k] - md_[k - 1];
    const double f1 = wb_[k] * cos_inc_[k] + mu_axial * force_at_tension(k, T);
    const double pred = T + ds * f1;
    const double f0 = wb_[k - 1] * cos_inc_[k - 1] + mu_axial * force_at_tension(k - 1, pred);
    T += 0.5 * ds * (f0 + f1);
  }
  return T;
}

}  // namespace drillcpp
