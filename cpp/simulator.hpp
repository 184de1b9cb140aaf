// The torsional drilling simulator: wave solver + top drive + bit + axial
// kinematics, stepping one output sample at a time, on an immutable Model
// with its own run Data (cpp/model.hpp, cpp/run_data.hpp). Everything is
// allocated in the constructor; reset() and the step functions allocate nothing.
#pragma once
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "axial.hpp"
#include "boundary.hpp"
#include "case_spec.hpp"
#include "depth_of_cut.hpp"
#include "formations.hpp"
#include "model.hpp"
#include "run_data.hpp"
#include "sliding_window.hpp"
#include "top_drive.hpp"
#include "wave_solver.hpp"

namespace drillcpp {

// Output columns of one sample (the C ABI exposes the same order).
enum SimColumn {
  kColTime = 0, kColOmegaTD, kColTauMotor, kColTauTop, kColOmegaBit, kColTauBit, kColRop, kColBitDepth,
  kColOnBottom, kColBitAngle, kColSSI, kColHoleDepth, kColWob,
  kColVBit, kColDepthOfCut, kColHookLoad, kColBitContact,  // ABI 1.3 (MODEL.md §12)
  kSimColumns
};
// Per-sample inputs when the caller drives the run with arrays.
enum SimInput { kInCommand = 0, kInRop, kInWob, kSimInputs };

struct StaticAnalysis {
  double breakoff_torque;  // int mu_s r_o F_N dx, N m
  double sliding_torque;   // int mu_k r_o F_N dx, N m
  double twist;            // twist at the top drive with the break-off torque distribution, rad
};

class Simulator {
 public:
  explicit Simulator(const CaseSpec& spec);
  void reset();
  // One output sample. `inputs` (kSimInputs values) overrides the schedules for
  // this sample when not null. Writes kSimColumns values to `out`.
  void step(const double* inputs, double* out);

  const Model& model() const { return *model_; }
  const Data& data() const { return data_; }
  const std::vector<Section>& sections() const { return model_->sections; }
  const TopDrive& top_drive() const { return td_; }
  const Grid& grid() const { return model_->grid; }
  const WaveSolver& solver() const { return data_.solver; }
  double time() const { return static_cast<double>(step_count_) * model_->grid.dt; }
  // Break-off and sliding torque, twist, for the normal force at the current WOB.
  StaticAnalysis static_analysis() const;
  // Axial wave energy on the axial grid (J); 0 when axial is off.
  double axial_energy() const { return model_->axial ? data_.axial.energy(model_->grid.dt) : 0.0; }

 private:
  // The coupled axial-torsional model ([axial] enabled, MODEL.md §12).
  void step_axial(const double* inputs, double* out);
  void coupled_bit(double wob, double dt);
  void write_sample(double* out, double rop, double bit_depth, bool on_bottom, double hole, double wob);
  // The inputs at time t: the caller's (`in`, where not NaN), else the schedules' (their cursors kept).
  double input(const double* in, int k, const Schedule& s, double t, std::size_t& cursor) const {
    return in && !std::isnan(in[k]) ? in[k] : s.at(t, cursor);
  }
  double command_at(const double* in, double t) { return input(in, kInCommand, model_->command(), t, cur_cmd_); }
  double rop_at(const double* in, double t) { return input(in, kInRop, model_->rop, t, cur_rop_); }
  double wob_at(const double* in, double t) { return input(in, kInWob, model_->wob, t, cur_wob_); }
  struct AxialBit {
    double x = 0, v = 0, W = 0, d = NAN, hole = INFINITY, F0 = 0;  // m, m/s, N, m, m MD, N
    bool contact = false;
  };
  AxialBit ab_;
  CutSurface surface_;
  Autodriller ad_;
  DepthOfCutLaw doc_;
  FormationLaws layers_;  // [bit] formations (empty: the model's bit everywhere)
  std::size_t cur_wsp_ = 0;

  std::shared_ptr<const Model> model_;
  Data data_;
  TopDrive td_;
  Axial axial_;
  BitEnd bit_;
  SlidingWindow ssi_;
  std::int64_t step_count_ = 0;
  std::size_t cur_cmd_ = 0, cur_rop_ = 0, cur_wob_ = 0;
};

}  // namespace drillcpp
