// The rig-state detector through the C ABI (docs/RIGSTATE.md): a scripted
// log's states and tracked depths against its truth, caller-sized rows,
// settings refused by name, a time going backwards refused with nothing
// changed, NaN rows unknown, NULL handles.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "drillcpp.h"
#include "require.hpp"
#include "rig_rows.hpp"

static bool contains(const char* s, const char* part) { return std::strstr(s, part) != nullptr; }

int main() {
  REQUIRE(drillcpp_abi_compatible(1, 7));
  drillcpp_rig* r = nullptr;
  REQUIRE(drillcpp_rig_create(&r) == DRILLCPP_OK && r);

  // names and WITS codes
  REQUIRE(std::string(drillcpp_rig_state_string(DRILLCPP_RIG_STATE_IN_SLIPS)) == "in_slips");
  REQUIRE(drillcpp_rig_state_string(DRILLCPP_RIG_STATES) == nullptr);
  REQUIRE(drillcpp_rig_state_wits(DRILLCPP_RIG_STATE_ROTATING_ON_BOTTOM) == 2);
  REQUIRE(drillcpp_rig_state_wits(DRILLCPP_RIG_STATE_SLIDING) == 2);
  REQUIRE(drillcpp_rig_state_wits(DRILLCPP_RIG_STATE_IN_SLIPS) == 3);
  REQUIRE(drillcpp_rig_state_wits(DRILLCPP_RIG_STATE_REAMING) == 4);
  REQUIRE(drillcpp_rig_state_wits(DRILLCPP_RIG_STATE_CIRCULATING) == 7);
  REQUIRE(drillcpp_rig_state_wits(DRILLCPP_RIG_STATE_TRIPPING_IN) == 8);
  REQUIRE(drillcpp_rig_state_wits(DRILLCPP_RIG_STATE_TRIPPING_OUT) == 9);
  REQUIRE(drillcpp_rig_state_wits(DRILLCPP_RIG_STATE_UNKNOWN) == 0);
  REQUIRE(drillcpp_rig_state_wits(-1) == -1);

  // settings: refused by name with the likely mistake; NaN un-sets the block weight
  REQUIRE(drillcpp_rig_set(r, DRILLCPP_RIG_P_RPM_ON, 60.0) == DRILLCPP_ERR_INVALID);
  REQUIRE(contains(drillcpp_rig_errmsg(r), "rig.rpm_on_rad_s = 60 rad/s is beyond 10 rad/s"));
  REQUIRE(contains(drillcpp_rig_errmsg(r), "rpm"));
  REQUIRE(drillcpp_rig_set(r, 99, 1.0) == DRILLCPP_ERR_INVALID);
  REQUIRE(contains(drillcpp_rig_errmsg(r), "unknown setting id 99"));
  REQUIRE(drillcpp_rig_set(r, DRILLCPP_RIG_P_SLIPS_MARGIN, NAN) == DRILLCPP_ERR_INVALID);
  double v = 0;
  REQUIRE(drillcpp_rig_get(r, DRILLCPP_RIG_P_SLIPS_MARGIN, &v) == DRILLCPP_OK && v == 80e3);
  REQUIRE(drillcpp_rig_set(r, DRILLCPP_RIG_P_BLOCK_WEIGHT, 300e3) == DRILLCPP_OK);
  REQUIRE(drillcpp_rig_set(r, DRILLCPP_RIG_P_BLOCK_WEIGHT, NAN) == DRILLCPP_OK);
  REQUIRE(drillcpp_rig_get(r, DRILLCPP_RIG_P_BLOCK_WEIGHT, &v) == DRILLCPP_OK && std::isnan(v));
  const char *key = nullptr, *unit = nullptr;
  REQUIRE(drillcpp_rig_param_info(DRILLCPP_RIG_P_ON_BOTTOM_TOL, &key, &unit, &v) == DRILLCPP_OK);
  REQUIRE(std::string(key) == "on_bottom_tolerance_m" && std::string(unit) == "m" && v == 0.3);
  REQUIRE(drillcpp_rig_param_info(DRILLCPP_RIG_P_COUNT, &key, &unit, &v) == DRILLCPP_ERR_INVALID);

  // the scripted log, depths tracked from the block, starting depth given
  RigLog g = scripted_rig_log();
  const size_t n = g.n();
  REQUIRE(drillcpp_rig_set(r, DRILLCPP_RIG_P_INITIAL_BIT_DEPTH, 1000.0) == DRILLCPP_OK);
  std::vector<double> out(n * DRILLCPP_RIG_OUTPUTS);
  REQUIRE(drillcpp_rig_run(r, n, g.rows.data(), DRILLCPP_RIG_INPUTS, out.data(), DRILLCPP_RIG_OUTPUTS) == DRILLCPP_OK);
  size_t right = 0;
  double worst = 0;
  for (size_t i = 0; i < n; ++i) {
    const double* o = &out[i * DRILLCPP_RIG_OUTPUTS];
    right += static_cast<int>(o[DRILLCPP_RIG_OUT_STATE]) == g.truth[i];
    REQUIRE(o[DRILLCPP_RIG_OUT_WITS] == drillcpp_rig_state_wits(static_cast<int>(o[DRILLCPP_RIG_OUT_STATE])));
    worst = std::fmax(worst, std::fabs(o[DRILLCPP_RIG_OUT_BIT_DEPTH] - g.bit[i]));
  }
  std::printf("scripted log: %zu of %zu rows right (%.1f %%), bit depth within %.3g m\n", right, n,
              100.0 * right / n, worst);
  REQUIRE(right >= 0.95 * n);
  REQUIRE(worst < 0.05);  // no noise: only the slips transitions' rows can lag
  // the block weight was learned at the connection
  REQUIRE(std::fabs(out[(n - 1) * DRILLCPP_RIG_OUTPUTS + DRILLCPP_RIG_OUT_BLOCK_WEIGHT] - 300e3) < 1.0);

  // live feed: update row by row gives the same rows as run
  REQUIRE(drillcpp_rig_reset(r) == DRILLCPP_OK);
  std::vector<double> live(n * DRILLCPP_RIG_OUTPUTS);
  for (size_t i = 0; i < n; ++i)
    REQUIRE(drillcpp_rig_update(r, &g.rows[i * DRILLCPP_RIG_INPUTS], DRILLCPP_RIG_INPUTS,
                                &live[i * DRILLCPP_RIG_OUTPUTS], DRILLCPP_RIG_OUTPUTS) == DRILLCPP_OK);
  for (size_t k = 0; k < live.size(); ++k)
    REQUIRE((std::isnan(live[k]) && std::isnan(out[k])) || live[k] == out[k]);

  // a time going backwards in a batch: refused, nothing changed
  double bad[2 * DRILLCPP_RIG_INPUTS];
  std::memcpy(bad, &g.rows[0], sizeof bad);
  bad[DRILLCPP_RIG_IN_TIME] = g.t + 10;
  bad[DRILLCPP_RIG_INPUTS + DRILLCPP_RIG_IN_TIME] = g.t + 5;
  double o2[2 * DRILLCPP_RIG_OUTPUTS];
  REQUIRE(drillcpp_rig_run(r, 2, bad, DRILLCPP_RIG_INPUTS, o2, DRILLCPP_RIG_OUTPUTS) == DRILLCPP_ERR_INVALID);
  REQUIRE(contains(drillcpp_rig_errmsg(r), "row 1 time"));
  bad[DRILLCPP_RIG_IN_TIME] = g.t - 100;
  REQUIRE(drillcpp_rig_update(r, bad, DRILLCPP_RIG_INPUTS, o2, DRILLCPP_RIG_OUTPUTS) == DRILLCPP_ERR_INVALID);

  // caller-sized rows: 3 input columns (time, block, hook load), 12 output columns
  REQUIRE(drillcpp_rig_reset(r) == DRILLCPP_OK);
  double in3[3] = {0, 20, 700e3}, o12[12];
  REQUIRE(drillcpp_rig_update(r, in3, 3, o12, 12) == DRILLCPP_OK);
  for (int k = DRILLCPP_RIG_OUTPUTS; k < 12; ++k) REQUIRE(std::isnan(o12[k]));
  REQUIRE(o12[DRILLCPP_RIG_OUT_STATE] == DRILLCPP_RIG_STATE_UNKNOWN);  // no RPM: rotation not known
  double o1[1];
  in3[0] = 1;
  REQUIRE(drillcpp_rig_update(r, in3, 3, o1, 1) == DRILLCPP_OK && o1[0] == 1);

  // NaN rows: unknown, never a failure
  double nanrow[DRILLCPP_RIG_INPUTS];
  for (double& x : nanrow) x = NAN;
  REQUIRE(drillcpp_rig_update(r, nanrow, DRILLCPP_RIG_INPUTS, o12, DRILLCPP_RIG_OUTPUTS) == DRILLCPP_OK);
  REQUIRE(o12[DRILLCPP_RIG_OUT_STATE] == DRILLCPP_RIG_STATE_UNKNOWN && o12[DRILLCPP_RIG_OUT_WITS] == 0);

  // NULL handles and arrays
  REQUIRE(drillcpp_rig_create(nullptr) == DRILLCPP_ERR_NULL);
  REQUIRE(drillcpp_rig_update(nullptr, in3, 3, o1, 1) == DRILLCPP_ERR_NULL);
  REQUIRE(drillcpp_rig_run(r, 1, nullptr, 3, o1, 1) == DRILLCPP_ERR_NULL);
  REQUIRE(drillcpp_rig_run(r, 1, in3, 0, o1, 1) == DRILLCPP_ERR_INVALID);
  REQUIRE(contains(drillcpp_rig_errmsg(nullptr), "NULL"));
  drillcpp_rig_destroy(nullptr);
  drillcpp_rig_destroy(r);
  std::printf("rig state: ok\n");
  return 0;
}
