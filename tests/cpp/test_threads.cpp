// Independent handles in parallel threads give bit-identical results to the
// same runs done one after another.
#include <cstring>
#include <thread>
#include <vector>

#include "common_case.hpp"

static std::vector<double> run_case(double rpm) {
  drillcpp_case* c = make_test_case(rpm, 300);
  drillcpp_sim* s = nullptr;
  REQUIRE(drillcpp_sim_create(c, &s) == DRILLCPP_OK);
  std::vector<double> out(1500 * DRILLCPP_SIM_COLUMNS);
  REQUIRE(drillcpp_sim_run(s, 1500, nullptr, out.data()) == DRILLCPP_OK);
  drillcpp_sim_destroy(s);
  drillcpp_case_destroy(c);
  return out;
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
  std::printf("4 parallel runs identical to serial runs\n");
  return 0;
}
