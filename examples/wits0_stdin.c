/* WITS level 0 in C: the observer on a rig's WITS0 frames. Reads frames
 * ("&&", one item a line: a 4-digit code then its value, "!!") from standard
 * input, or from FRAMES when given, and feeds each whole frame to
 * drillcpp_obs_update as it arrives, printing one estimate line per frame,
 * flushed. The C library keeps no sockets: pipe a TCP feed in
 * (`nc RIG 5000 | ./wits0_stdin`) or give a serial device as FRAMES.
 *
 *   ./wits0_stdin [CASE.toml [FRAMES]]      default: cases/paper_1750m.toml, stdin
 *
 * Record 01 items, metric (docs/WITS0.md): 0105 date YYMMDD and 0106 time
 * HHMMSS[.ffffff] (the time: seconds since the first frame), 0120 rotary
 * speed [rpm], 0118 rotary torque [kN.m], 0113 ROP [m/h], 0108 bit depth [m],
 * 0110 hole depth [m], 0116 WOB [kdaN = 10 kN]. -999.25, an empty value or one
 * that is not a number is a null (a dropout for speed and torque). A frame cut
 * short (a "&&" before its "!!") is dropped, a line that is no item ignored;
 * a frame without a time (or with a date or time of day that is none, such
 * as month 13 or hour 99) is dropped; a line over MAX_LINE bytes is skipped
 * to its end and counted garbled; the counts go to stderr at the end. Exit
 * status: 0 at the end of the feed, 1 when the library fails or the feed
 * cannot be read, 2 when FRAMES cannot be opened.
 * Output: t_s,omega_bit_rad_s,tau_bit_Nm,mu_static,mu_kinetic,a1_N,a2_Nm,
 * health,flags (as examples/stream.c).
 *
 * Build: cc wits0_stdin.c $(pkg-config --cflags --libs drillcpp) -lm */
#include <ctype.h>
#include <drillcpp.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_CASE "cases/paper_1750m.toml"
#define MAX_LINE 512
#define PI 3.14159265358979323846

/* Days since 1970-01-01 of a civil date (H. Hinnant's days_from_civil). */
static long days_from_civil(long y, long m, long d) {
  long era, yoe, doy, doe;
  y -= m <= 2;
  era = (y >= 0 ? y : y - 399) / 400;
  yoe = y - era * 400;
  doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

/* The item's value, or NAN for a null or a value that is not a number. */
static double value(const char* s) {
  char* end;
  double v;
  while (isspace((unsigned char)*s)) ++s;
  if (*s == '\0') return NAN;
  v = strtod(s, &end);
  while (isspace((unsigned char)*end)) ++end;
  if (*end != '\0' || v == -999.25) return NAN;
  return v;
}

/* Seconds since 1970 of 0105 YYMMDD and 0106 HHMMSS[.f]; NAN when either is
 * missing, not finite, out of range (checked before any cast: a double beyond
 * a long is undefined behaviour) or no date or time of day. */
static double frame_time(double date, double hms) {
  static const int mdays[12] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  long d, t, yy, y, mo, dd, hh, mi, ss;
  if (!isfinite(date) || !isfinite(hms) || date < 0 || hms < 0 || date >= 1e6 || hms >= 1e6) return NAN;
  d = (long)date;
  t = (long)hms;
  yy = d / 10000;
  y = yy < 70 ? 2000 + yy : 1900 + yy;
  mo = d / 100 % 100;
  dd = d % 100;
  hh = t / 10000;
  mi = t / 100 % 100;
  ss = t % 100;
  if (mo < 1 || mo > 12 || dd < 1 || dd > mdays[mo - 1] ||
      (mo == 2 && dd == 29 && !(y % 4 == 0 && (y % 100 != 0 || y % 400 == 0))) || hh > 23 || mi > 59 || ss > 59)
    return NAN;
  return (double)days_from_civil(y, mo, dd) * 86400.0 + (double)(hh * 3600 + mi * 60 + ss) + (hms - (double)t);
}

int main(int argc, char** argv) {
  const char* path = argc > 1 ? argv[1] : DEFAULT_CASE;
  FILE* in = stdin;
  char line[MAX_LINE];
  int in_frame = 0, st, rc = 0, ch;
  long frames = 0, cut_short = 0, garbled = 0, no_time = 0, refused = 0;
  double meas[DRILLCPP_MEAS_COLUMNS], est[DRILLCPP_EST_COLUMNS], date = NAN, hms = NAN, t0 = NAN;
  /* Ownership: c (the case) and o (the observer) are ours, made by drillcpp_case_load_file and
   * drillcpp_obs_create and freed by their *_destroy (NULL accepted) before every return once made;
   * c outlives o. The strings of drillcpp_case_errmsg(c) and drillcpp_obs_errmsg(o) belong to their
   * handle, valid until the next call on it: printed at once, never kept or freed. */
  drillcpp_case* c = NULL;
  drillcpp_obs* o = NULL;

  if (!drillcpp_abi_compatible(DRILLCPP_ABI_MAJOR, DRILLCPP_ABI_MINOR)) {
    fprintf(stderr, "wits0_stdin: library %s cannot serve ABI %d.%d\n", drillcpp_version_string(),
            DRILLCPP_ABI_MAJOR, DRILLCPP_ABI_MINOR);
    return 1;
  }
  if (argc > 2 && !(in = fopen(argv[2], "r"))) {
    fprintf(stderr, "wits0_stdin: cannot open %s\n", argv[2]);
    return 2;
  }
  if (drillcpp_case_load_file(path, &c) != DRILLCPP_OK) {
    fprintf(stderr, "wits0_stdin: %s\n", c ? drillcpp_case_errmsg(c) : "out of memory");
    drillcpp_case_destroy(c);
    return 1;
  }
  if (drillcpp_obs_create(c, &o) != DRILLCPP_OK) {
    fprintf(stderr, "wits0_stdin: %s\n", drillcpp_case_errmsg(c));
    drillcpp_case_destroy(c);
    return 1;
  }
  printf("t_s,omega_bit_rad_s,tau_bit_Nm,mu_static,mu_kinetic,a1_N,a2_Nm,health,flags\n");
  fflush(stdout);
  while (fgets(line, sizeof line, in)) {
    char* s = line;
    int k, code;
    if (!strchr(s, '\n') && strlen(s) == sizeof line - 1) { /* a line too long: skip the rest of it */
      while ((ch = getc(in)) != EOF && ch != '\n') {
      }
      ++garbled;
      continue;
    }
    s[strcspn(s, "\r\n")] = '\0';
    while (isspace((unsigned char)*s)) ++s;
    if (strcmp(s, "&&") == 0) {
      cut_short += in_frame; /* the frame before never ended: dropped */
      in_frame = 1;
      for (k = 0; k < DRILLCPP_MEAS_COLUMNS; ++k) meas[k] = NAN;
      date = hms = NAN;
      continue;
    }
    if (!in_frame || *s == '\0') continue;
    if (strcmp(s, "!!") == 0) {
      double t = frame_time(date, hms);
      in_frame = 0;
      ++frames;
      if (isnan(t)) {
        ++no_time;
        continue;
      }
      if (isnan(t0)) t0 = t;
      meas[DRILLCPP_MEAS_TIME] = floor((t - t0) * 1e6 + 0.5) / 1e6; /* whole microseconds, as the stamps */
      st = drillcpp_obs_update(o, meas, DRILLCPP_MEAS_COLUMNS, est, DRILLCPP_EST_COLUMNS);
      if (st == DRILLCPP_ERR_INVALID) { /* a refused time: the observer is unchanged */
        ++refused;
        fprintf(stderr, "wits0_stdin: frame %ld skipped: %s\n", frames, drillcpp_obs_errmsg(o));
        continue;
      }
      if (st != DRILLCPP_OK) {
        fprintf(stderr, "wits0_stdin: frame %ld: %s\n", frames, drillcpp_obs_errmsg(o));
        rc = 1;
        break;
      }
      printf("%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d\n", est[DRILLCPP_EST_TIME], est[DRILLCPP_EST_OMEGA_BIT],
             est[DRILLCPP_EST_TAU_BIT], est[DRILLCPP_EST_MU_STATIC], est[DRILLCPP_EST_MU_KINETIC],
             est[DRILLCPP_EST_A1], est[DRILLCPP_EST_A2], (int)est[DRILLCPP_EST_HEALTH], (int)est[DRILLCPP_EST_FLAGS]);
      fflush(stdout);
      /* the rest of the string, while the next frame is on its way */
      if (drillcpp_obs_prepare(o) != DRILLCPP_OK) {
        fprintf(stderr, "wits0_stdin: frame %ld: %s\n", frames, drillcpp_obs_errmsg(o));
        rc = 1;
        break;
      }
      continue;
    }
    for (k = 0; k < 4; ++k)
      if (!isdigit((unsigned char)s[k])) break;
    if (k < 4) {
      ++garbled;
      continue;
    }
    code = (s[0] - '0') * 1000 + (s[1] - '0') * 100 + (s[2] - '0') * 10 + (s[3] - '0');
    s += 4;
    switch (code) {
      case 105: date = value(s); break;
      case 106: hms = value(s); break;
      case 120: meas[DRILLCPP_MEAS_OMEGA_TD] = value(s) * PI / 30.0; break;
      case 118: meas[DRILLCPP_MEAS_TORQUE] = value(s) * 1000.0; break;
      case 113: meas[DRILLCPP_MEAS_ROP] = value(s) / 3600.0; break;
      case 108: meas[DRILLCPP_MEAS_BIT_DEPTH] = value(s); break;
      case 110: meas[DRILLCPP_MEAS_HOLE_DEPTH] = value(s); break;
      case 116: meas[DRILLCPP_MEAS_WOB] = value(s) * 10000.0; break;
      default: break; /* an item this example does not read */
    }
  }
  if (rc == 0 && ferror(in)) { /* a read error (or FRAMES a directory): not the end of the feed */
    fprintf(stderr, "wits0_stdin: cannot read %s: %s\n", argc > 2 ? argv[2] : "standard input", strerror(errno));
    rc = 1;
  }
  cut_short += in_frame;
  fprintf(stderr, "wits0_stdin: %ld frames; %ld cut short, %ld garbled lines, %ld without a time, %ld refused\n",
          frames, cut_short, garbled, no_time, refused);
  if (in != stdin) fclose(in);
  drillcpp_obs_destroy(o);
  drillcpp_case_destroy(c);
  return rc;
}
