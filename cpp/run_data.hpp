// One run's data on an immutable Model (cpp/model.hpp): the wave solver's
// state (alpha, beta, and the friction capacity per node), the normal force
// for the current WOB. Every buffer is allocated by the constructor; reset()
// and apply_wob() allocate nothing. A new WOB changes the Data, never the Model.
#pragma once
#include <memory>

#include "model.hpp"
#include "survey.hpp"
#include "wave_solver.hpp"

namespace drillcpp {

struct Data {
  // At rest, WOB 0. Shares the model's wave coefficients (kept alive by the solver).
  explicit Data(const std::shared_ptr<const Model>& model);
  // Rest, WOB 0.
  void reset();
  // Soft string: the normal force (tension and F_N, O(N)) and the friction
  // capacity for this WOB, when it changed. Weight-only: F_N does not depend
  // on WOB, nothing to do.
  bool apply_wob(double wob);  // true: the normal force changed
  bool wob_changes(double wob) const { return soft_string_ && wob != wob_; }  // apply_wob(wob) would change it
  // The state for a checkpoint: the WOB the normal force is at, the solver's
  // state; reading recomputes the normal force and capacity for that WOB.
  template <class A>
  void serialize(A& a) {
    double w = wob_;
    a.io(w);
    if (a.reading()) {
      nf.update(w);
      solver.set_normal_force(nf.force());
      wob_ = w;
    }
    solver.serialize(a);
  }

  WaveSolver solver;  // alpha, beta, friction capacity
  WaveSolver axial;   // the axial waves (v, F), when the model has them (no side friction)
  NormalForce nf;     // normal force and tension at the current WOB

 private:
  bool soft_string_ = false;
  double wob_ = 0;  // the WOB nf is evaluated at
};

}  // namespace drillcpp
