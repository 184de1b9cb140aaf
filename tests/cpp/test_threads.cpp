// Independent handles in parallel threads give bit-identical results to the
// same runs done one after another.
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

#include "common_case.hpp"

static std::vector<double> run_case(double rpm) {
  drillcpp_case* c = make_test_case(rpm, 300);
  drillcpp_sim* s = nullptr;
  REQUIRE(drillcpp_sim_create(c, &s) == DRILLCPP_OK);
  std::vector<double> out(1500 * DRILLCPP_SIM_COLUMNS);
  REQUIRE(drillcpp_sim_run(s, 1500, nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
  drillcpp_sim_destroy(s);
  drillcpp_case_destroy(c);
  return out;
}

// The observer fed with a simulator's surface signals.
static std::vector<double> run_observer(double rpm) {
  drillcpp_case* c = make_test_case(rpm, 300);
  REQUIRE(drillcpp_case_set(c, DRILLCPP_P_OBS_MU_STATIC, 0.25) == DRILLCPP_OK);
  REQUIRE(drillcpp_case_set(c, DRILLCPP_P_OBS_MU_KINETIC, 0.15) == DRILLCPP_OK);
  drillcpp_sim* s = nullptr;
  drillcpp_obs* o = nullptr;
  REQUIRE(drillcpp_sim_create(c, &s) == DRILLCPP_OK);
  REQUIRE(drillcpp_obs_create(c, &o) == DRILLCPP_OK);
  std::vector<double> out(1500 * DRILLCPP_SIM_COLUMNS), est(DRILLCPP_EST_COLUMNS * 1500);
  REQUIRE(drillcpp_sim_run(s, 1500, nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
  for (int i = 0; i < 1500; ++i) {
    const double* r = &out[i * DRILLCPP_SIM_COLUMNS];
    const double m[DRILLCPP_MEAS_COLUMNS] = {r[DRILLCPP_COL_TIME], r[DRILLCPP_COL_OMEGA_TD], r[DRILLCPP_COL_TAU_MOTOR],
                                             r[DRILLCPP_COL_ROP], NAN, NAN, r[DRILLCPP_COL_WOB], r[DRILLCPP_COL_ON_BOTTOM]};
    REQUIRE(drillcpp_obs_update(o, m, DRILLCPP_MEAS_COLUMNS, &est[i * DRILLCPP_EST_COLUMNS], DRILLCPP_EST_COLUMNS) == DRILLCPP_OK);
  }
  drillcpp_obs_destroy(o);
  drillcpp_sim_destroy(s);
  drillcpp_case_destroy(c);
  return est;
}

int main() {
  const double rpms[] = {40, 60, 80, 100};
  std::vector<std::vector<double>> serial, parallel(4);
  for (double r : rpms) serial.push_back(run_case(r));
  std::vector<std::thread> th;
  for (int i = 0; i < 4; ++i) th.emplace_back([&, i] { parallel[i] = run_case(rpms[i]); });
  for (auto& t : th) t.join();
  // Bitwise comparison (outputs may hold NaN, e.g. SSI before the bit turns).
  auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
  };
  for (int i = 0; i < 4; ++i) REQUIRE(same(serial[i], parallel[i]));
  // The runs differ from each other, so equality above is not trivial.
  REQUIRE(!same(serial[0], serial[1]));
  std::vector<std::vector<double>> oserial, oparallel(4);
  for (double r : rpms) oserial.push_back(run_observer(r));
  std::vector<std::thread> oth;
  for (int i = 0; i < 4; ++i) oth.emplace_back([&, i] { oparallel[i] = run_observer(rpms[i]); });
  for (auto& t : oth) t.join();
  for (int i = 0; i < 4; ++i) REQUIRE(same(oserial[i], oparallel[i]));
  REQUIRE(!same(oserial[0], oserial[1]));
  std::printf("4 parallel simulator runs and 4 observer runs identical to serial runs\n");
  return 0;
}
