// A small but complete case built through the C ABI, shared by the C++ tests.
#pragma once
#include <drillcpp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "require.hpp"

// Appends a section with its values set one id at a time (0: default).
inline void add_section(drillcpp_case* c, const char* name, double length, double od, double id, double G, double rho,
                        double contact_radius = 0, double polar_moment = 0, double area = 0) {
  size_t i = 0;
  REQUIRE(drillcpp_case_add_section(c, name, &i) == DRILLCPP_OK);
  const double v[DRILLCPP_SEC_COUNT] = {length, od, id, G, rho, contact_radius, polar_moment, area};
  for (int p = 0; p < DRILLCPP_SEC_COUNT; ++p) REQUIRE(drillcpp_case_set_section(c, i, p, v[p]) == DRILLCPP_OK);
}

// Three sections in a 3-D well, soft-string, PI top drive, drilling on bottom
// with a WOB ramp, so every branch of the step is exercised.
inline drillcpp_case* make_test_case(double rpm = 60.0, int cells = 400) {
  const double deg = M_PI / 180.0;
  drillcpp_case* c = nullptr;
  REQUIRE(drillcpp_case_create(&c) == DRILLCPP_OK);
  add_section(c, "dp", 1500, 0.127, 0.1086, 61e9, 7850, 0, 0, 0);
  add_section(c, "hwdp", 150, 0.127, 0.0762, 61e9, 7850, 0.08, 0, 0);
  add_section(c, "dc", 100, 0.171, 0.0714, 67e9, 7850, 0, 0, 0);
  double md[] = {0, 300, 900, 1400, 2000};
  double inc[] = {0, 0, 35 * deg, 50 * deg, 50 * deg};
  double azi[] = {0, 0, 20 * deg, 60 * deg, 60 * deg};
  REQUIRE(drillcpp_case_set_survey(c, 5, md, inc, azi) == DRILLCPP_OK);
  REQUIRE(drillcpp_case_set(c, DRILLCPP_P_NORMAL_FORCE, 1) == DRILLCPP_OK);
  REQUIRE(drillcpp_case_set(c, DRILLCPP_P_MUD_DENSITY, 1200) == DRILLCPP_OK);
  REQUIRE(drillcpp_case_set(c, DRILLCPP_P_MU_STATIC, 0.35) == DRILLCPP_OK);
  REQUIRE(drillcpp_case_set(c, DRILLCPP_P_MU_KINETIC, 0.25) == DRILLCPP_OK);
  REQUIRE(drillcpp_case_set(c, DRILLCPP_P_VISCOUS_DAMPING, 0.05) == DRILLCPP_OK);
  REQUIRE(drillcpp_case_set(c, DRILLCPP_P_CELLS, cells) == DRILLCPP_OK);
  REQUIRE(drillcpp_case_set(c, DRILLCPP_P_BIT_A1, 2.2e6) == DRILLCPP_OK);
  REQUIRE(drillcpp_case_set(c, DRILLCPP_P_BIT_A2, 4.6e3) == DRILLCPP_OK);
  REQUIRE(drillcpp_case_set(c, DRILLCPP_P_HOLE_DEPTH, 1750.05) == DRILLCPP_OK);
  double t[] = {0, 3}, sp[] = {0, rpm * M_PI / 30};
  REQUIRE(drillcpp_case_set_schedule(c, DRILLCPP_S_SETPOINT, 2, t, sp) == DRILLCPP_OK);
  double tr[] = {0, 4, 6}, rop[] = {0, 0, 0.01};
  REQUIRE(drillcpp_case_set_schedule(c, DRILLCPP_S_ROP, 3, tr, rop) == DRILLCPP_OK);
  double tw[] = {0, 8, 12}, wob[] = {0, 0, 80e3};
  REQUIRE(drillcpp_case_set_schedule(c, DRILLCPP_S_WOB, 3, tw, wob) == DRILLCPP_OK);
  return c;
}
