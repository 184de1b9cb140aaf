// Well survey (minimum curvature between stations) and the normal force the
// borehole wall exerts on the string: weight-only (2018) or soft-string
// (buoyed weight plus tension times curvature, 3-D Johancsik form).
#pragma once
#include <Eigen/Core>
#include <array>
#include <vector>

#include "geometry.hpp"

namespace drillcpp {

using Vec3 = std::array<double, 3>;  // (north, east, down)

class Survey {
 public:
  Survey() = default;
  // md in m, inclination and azimuth in rad. Validates every field.
  Survey(std::vector<double> md, std::vector<double> inc, std::vector<double> azi);

  std::size_t size() const { return md_.size(); }
  double md_first() const { return md_.front(); }
  double md_last() const { return md_.back(); }
  // Unit tangent t and its derivative dt/dMD on the minimum-curvature arc
  // through `md`. Beyond the last station the hole is extended straight.
  void tangent(double md, Vec3& t, Vec3& dt_dmd) const;

 private:
  std::vector<double> md_, inc_, azi_;
  std::vector<Vec3> t_;        // station tangents
  std::vector<double> dogleg_; // interval dogleg angles
};

enum class NormalForceModel { WeightOnly = 0, SoftString = 1 };

// Per-node normal force. Geometry is evaluated once; `update(wob)` recomputes
// tension and F_N in place (no allocation) when the weight on bit changes.
class NormalForce {
 public:
  NormalForce() = default;
  NormalForce(const std::vector<Section>& sections, const Survey& survey, double md_top,
              NormalForceModel model, double mud_density, double gravity);
  void update(double wob);
  // F_N at WOB `wob` on nodes [lo, lo + len) into `out`, this object left as
  // it is (the observer's windows): the values update(wob) gives there.
  void force_range(double wob, Eigen::Index lo, Eigen::Index len, double* out) const;
  const Eigen::ArrayXd& force() const { return fn_; }       // N/m per node
  const Eigen::ArrayXd& tension() const { return tension_; } // N per node
  const Eigen::ArrayXd& inclination() const { return inc_; } // rad per node
  const Eigen::ArrayXd& md() const { return md_; }
  // The effective tension at the top node with axial friction along the
  // string (soft string, Johancsik): integrated from the bit up,
  // dT/ds = w_b cos(inc) + mu_axial F_N(T), F_N from the tension being
  // integrated (Heun's step, node to node). mu_axial > 0: the string moves
  // up (pick-up, tripping out); < 0: down (slack-off, tripping in); 0: the
  // rotating string's tension[0] at that WOB. Allocates nothing.
  double top_tension(double wob, double mu_axial) const;

 private:
  double force_at(Eigen::Index k, double wob) const;  // F_N at node k
  double force_at_tension(Eigen::Index k, double T) const;  // F_N at node k under effective tension T
  NormalForceModel model_ = NormalForceModel::WeightOnly;
  // t0_: the effective tension at WOB 0, int_x^L w_b cos(inc) (trapezoid
  // from the bit up); at a WOB the tension is t0_ - WOB, node by node.
  Eigen::ArrayXd md_, wb_, cos_inc_, inc_, fn_, tension_, t0_;
  Eigen::Array<double, Eigen::Dynamic, 3> gperp_, dt_;  // weight direction normal to axis; dt/dMD
};

}  // namespace drillcpp
