#include "run_data.hpp"

namespace drillcpp {

Data::Data(const std::shared_ptr<const Model>& model)
    : solver(std::shared_ptr<const WaveCoefficients>(model, &model->wave)),
      nf(model->nf),
      soft_string_(model->normal_force == NormalForceModel::SoftString) {
  solver.set_normal_force(nf.force());  // the model's, at WOB 0
  if (model->axial) axial = WaveSolver(std::shared_ptr<const WaveCoefficients>(model, &model->axial_wave));
}

void Data::reset() {
  axial.reset();
  solver.reset();
  nf.update(0.0);
  solver.set_normal_force(nf.force());
  wob_ = 0;
}

bool Data::apply_wob(double wob) {
  if (!soft_string_ || wob == wob_) return false;
  nf.update(wob);
  solver.set_normal_force(nf.force());
  wob_ = wob;
  return true;
}

}  // namespace drillcpp
