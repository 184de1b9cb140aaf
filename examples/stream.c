/* A live feed in C: the observer on samples as they arrive. Reads a CSV log
 * on standard input (a header line of column names, then one sample per
 * line, SI units), updates the observer with each sample as soon as its
 * line is read, and prints one estimate line per sample, flushed, so a pipe
 * (a rig's data feed, `tail -f`) sees it at once. Gaps and dropouts (empty
 * cells) are the observer's to handle; a refused sample (time backwards or
 * beyond the gap limit) is reported on stderr and skipped. After each
 * estimate is printed, drillcpp_obs_prepare does the part of the work the
 * estimate did not need (ABI 1.5), off the sample's critical path.
 *
 *   ./stream [CASE.toml] < log.csv      default: cases/paper_1750m.toml
 *
 * Columns are found by name: t_s, omega_td_rad_s, tau_top_Nm (or
 * tau_motor_Nm with [observer] input = "motor-torque"), and the optional
 * rop_m_s, bit_depth_m, hole_depth_m, wob_N, on_bottom; other columns are
 * ignored. Output: t_s,omega_bit_rad_s,tau_bit_Nm,mu_static,mu_kinetic,a1_N,
 * a2_Nm,health,flags. With no input it prints nothing and exits 0.
 *
 * Build: cc stream.c $(pkg-config --cflags --libs drillcpp) -lm */
#include <drillcpp.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_CASE "cases/paper_1750m.toml"
#define MAX_COLS 64
#define MAX_LINE 4096

/* The measurement column of a log column name, or -1 (ignored). */
static int meas_column(const char* name) {
  static const char* const names[DRILLCPP_MEAS_COLUMNS] = {"t_s",         "omega_td_rad_s", "tau_top_Nm", "rop_m_s",
                                                           "bit_depth_m", "hole_depth_m",   "wob_N",      "on_bottom"};
  int k;
  if (strcmp(name, "tau_motor_Nm") == 0) return DRILLCPP_MEAS_TORQUE;
  for (k = 0; k < DRILLCPP_MEAS_COLUMNS; ++k)
    if (strcmp(name, names[k]) == 0) return k;
  return -1;
}

/* Splits a line at commas in place; returns the number of fields. */
static int split(char* line, char** fields) {
  int n = 0;
  char* p = line;
  line[strcspn(line, "\r\n")] = '\0';
  while (n < MAX_COLS) {
    fields[n++] = p;
    p = strchr(p, ',');
    if (!p) break;
    *p++ = '\0';
  }
  return n;
}

int main(int argc, char** argv) {
  const char* path = argc > 1 ? argv[1] : DEFAULT_CASE;
  char line[MAX_LINE];
  char* fields[MAX_COLS];
  int map[MAX_COLS], ncols, k, have_time = 0, have_torque = 0;
  long lineno = 1;
  double meas[DRILLCPP_MEAS_COLUMNS], est[DRILLCPP_EST_COLUMNS];
  drillcpp_case* c = NULL;
  drillcpp_obs* o = NULL;

  if (!drillcpp_abi_compatible(DRILLCPP_ABI_MAJOR, DRILLCPP_ABI_MINOR)) {
    fprintf(stderr, "stream: library %s cannot serve ABI %d.%d\n", drillcpp_version_string(), DRILLCPP_ABI_MAJOR,
            DRILLCPP_ABI_MINOR);
    return 1;
  }
  if (!fgets(line, sizeof line, stdin)) return 0; /* no input: nothing to do */
  ncols = split(line, fields);
  for (k = 0; k < ncols; ++k) {
    map[k] = meas_column(fields[k]);
    have_time |= map[k] == DRILLCPP_MEAS_TIME;
    have_torque |= map[k] == DRILLCPP_MEAS_TORQUE;
  }
  if (!have_time || !have_torque) {
    fprintf(stderr, "stream: the header needs t_s, omega_td_rad_s and tau_top_Nm (or tau_motor_Nm)\n");
    return 2;
  }
  if (drillcpp_case_load_file(path, &c) != DRILLCPP_OK) {
    fprintf(stderr, "stream: %s\n", c ? drillcpp_case_errmsg(c) : "out of memory");
    drillcpp_case_destroy(c);
    return 1;
  }
  if (drillcpp_obs_create(c, &o) != DRILLCPP_OK) {
    fprintf(stderr, "stream: %s\n", drillcpp_case_errmsg(c));
    drillcpp_case_destroy(c);
    return 1;
  }
  printf("t_s,omega_bit_rad_s,tau_bit_Nm,mu_static,mu_kinetic,a1_N,a2_Nm,health,flags\n");
  fflush(stdout);
  while (fgets(line, sizeof line, stdin)) {
    int n = split(line, fields), st;
    ++lineno;
    if (n == 1 && fields[0][0] == '\0') continue; /* blank line */
    for (k = 0; k < DRILLCPP_MEAS_COLUMNS; ++k) meas[k] = NAN; /* not provided / dropout */
    for (k = 0; k < n && k < ncols; ++k) {
      char* end;
      double v;
      if (map[k] < 0 || fields[k][0] == '\0') continue;
      v = strtod(fields[k], &end);
      if (*end != '\0') {
        fprintf(stderr, "stream: line %ld: '%s' is not a number (a dropout)\n", lineno, fields[k]);
        continue;
      }
      meas[map[k]] = v;
    }
    st = drillcpp_obs_update(o, meas, DRILLCPP_MEAS_COLUMNS, est, DRILLCPP_EST_COLUMNS);
    if (st == DRILLCPP_ERR_INVALID) { /* a refused time: the observer is unchanged */
      fprintf(stderr, "stream: line %ld skipped: %s\n", lineno, drillcpp_obs_errmsg(o));
      continue;
    }
    if (st != DRILLCPP_OK) {
      fprintf(stderr, "stream: line %ld: %s\n", lineno, drillcpp_obs_errmsg(o));
      break;
    }
    printf("%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d\n", est[DRILLCPP_EST_TIME], est[DRILLCPP_EST_OMEGA_BIT],
           est[DRILLCPP_EST_TAU_BIT], est[DRILLCPP_EST_MU_STATIC], est[DRILLCPP_EST_MU_KINETIC], est[DRILLCPP_EST_A1],
           est[DRILLCPP_EST_A2], (int)est[DRILLCPP_EST_HEALTH], (int)est[DRILLCPP_EST_FLAGS]);
    fflush(stdout);
    /* The estimate is out: now, while the next line is on its way, the rest
     * of the string (the update stepped only its two ends), so the next
     * update is quick. */
    drillcpp_obs_prepare(o);
  }
  drillcpp_obs_destroy(o);
  drillcpp_case_destroy(c);
  return 0;
}
