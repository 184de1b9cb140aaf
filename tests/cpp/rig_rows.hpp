// A scripted rig log for the C++ rig-state tests (no noise): drilling on
// bottom, a connection (pick-up, slips with the block travelling up empty, a
// make-up spin), back to bottom, then a trip out of two stands. Each row is
// DRILLCPP_RIG_INPUTS values; truth[i] is the row's DRILLCPP_RIG_STATE_*.
#pragma once
#include <cmath>
#include <vector>

#include "drillcpp.h"

struct RigLog {
  std::vector<double> rows;
  std::vector<int> truth;
  std::vector<double> bit;  // true bit depth
  double t = 0, block = 30, depth = 1000, hole = 1000;
  void add(int state, double rpm, double flow, bool slips, double wob = 0) {
    double r[DRILLCPP_RIG_INPUTS];
    for (double& v : r) v = NAN;
    r[DRILLCPP_RIG_IN_TIME] = t;
    r[DRILLCPP_RIG_IN_BLOCK_POS] = block;
    r[DRILLCPP_RIG_IN_HOOK_LOAD] = slips ? 300e3 : 300e3 + 250.0 * depth - wob;
    r[DRILLCPP_RIG_IN_RPM] = rpm * M_PI / 30;
    r[DRILLCPP_RIG_IN_TORQUE] = rpm > 0 ? 8e3 : 0;
    r[DRILLCPP_RIG_IN_FLOW_IN] = flow;
    rows.insert(rows.end(), r, r + DRILLCPP_RIG_INPUTS);
    truth.push_back(state);
    bit.push_back(depth);
    t += 1;
  }
  void move(int state, double down, double speed, double rpm, double flow) {
    const int n = static_cast<int>(std::ceil(std::fabs(down) / speed));
    for (int i = 0; i < n; ++i) {
      block -= down / n;
      depth += down / n;
      add(state, rpm, flow, false);
    }
  }
  void slips(double travel) {
    for (int i = 0; i < 10; ++i) add(DRILLCPP_RIG_STATE_IN_SLIPS, 0, 0, true);
    for (int i = 0; i < 28; ++i) {
      block += travel / 28;
      add(DRILLCPP_RIG_STATE_IN_SLIPS, 0, 0, true);
    }
    for (int i = 0; i < 6; ++i) add(DRILLCPP_RIG_STATE_IN_SLIPS, i < 4 ? 40 : 0, 0, true);  // make-up spin
  }
  size_t n() const { return truth.size(); }
};

inline RigLog scripted_rig_log() {
  RigLog g;
  for (int i = 0; i < 600; ++i) {  // drilling 60 m/h
    g.block -= 60.0 / 3600;
    g.depth += 60.0 / 3600;
    g.hole = g.depth;
    g.add(DRILLCPP_RIG_STATE_ROTATING_ON_BOTTOM, 120, 0.04, false, 100e3);
  }
  g.move(DRILLCPP_RIG_STATE_TRIPPING_OUT, -2, 0.1, 0, 0.04);
  for (int i = 0; i < 30; ++i) g.add(DRILLCPP_RIG_STATE_CIRCULATING, 0, 0.04, false);
  g.slips(+28);
  for (int i = 0; i < 30; ++i) g.add(DRILLCPP_RIG_STATE_ROTATING_OFF_BOTTOM, 120, 0.04, false);
  g.move(DRILLCPP_RIG_STATE_REAMING, +2, 0.05, 120, 0.04);
  for (int i = 0; i < 300; ++i) {
    g.block -= 60.0 / 3600;
    g.depth += 60.0 / 3600;
    g.hole = g.depth;
    g.add(DRILLCPP_RIG_STATE_ROTATING_ON_BOTTOM, 120, 0.04, false, 100e3);
  }
  g.move(DRILLCPP_RIG_STATE_TRIPPING_OUT, -5, 0.1, 0, 0);
  for (int k = 0; k < 2; ++k) {
    g.slips(-28);  // block down empty
    g.move(DRILLCPP_RIG_STATE_TRIPPING_OUT, -28, 0.5, 0, 0);
  }
  return g;
}
