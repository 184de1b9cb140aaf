/* drillcpp: real-time torsional drill-string model, C ABI.
 *
 * Rules of this interface
 * - Every public name starts with drillcpp_ / DRILLCPP_.
 * - Handles are opaque. Each *_create has a *_destroy; destroy accepts NULL.
 * - Every function that can fail returns a status (DRILLCPP_OK = 0). The
 *   message of the last failure on a handle is returned by *_errmsg(handle);
 *   the pointer is owned by the handle and valid until the next call on it.
 *   *_errfield(handle) (ABI 1.8) names the value that failure is about
 *   ("friction.mu_static", "section[0].od_m"; "" if none), with the same lifetime.
 *   A failing *_create writes its message into the case handle it was given.
 * - No exception, abort or longjmp crosses this interface.
 * - Allocation happens only in drillcpp_case_* calls and in *_create. The
 *   step, run, update, prepare, profile, set_state, save, load and getter
 *   calls never allocate (a failing call may, to store its message).
 * - There is no global mutable state. A handle must be used by one thread at
 *   a time; independent handles may run in parallel threads.
 * - All quantities are SI: m, s, rad, rad/s, N, N m, kg, Pa. No exception.
 * - Array arguments are caller-owned; the library reads or writes exactly the
 *   documented number of elements and keeps no pointer after the call returns.
 *   Strings returned by the library (messages, version, warnings) are owned
 *   by the library (static) or by the handle (until the next call on it or
 *   its destruction); the caller never frees them.
 * - Rows are caller-sized: every call that reads or writes rows takes the
 *   caller's column count (its row stride). The library reads only the
 *   columns the caller has (missing inputs count as "not provided") and
 *   writes only min(caller, library) columns, setting any further caller
 *   columns to NaN. A caller built against an older minor ABI therefore never
 *   sees its buffers overrun by a library that has grown columns.
 * - Compatibility: a library serves callers built against the same ABI major
 *   and an equal or lower minor; check with drillcpp_abi_compatible(
 *   DRILLCPP_ABI_MAJOR, DRILLCPP_ABI_MINOR) at start-up.
 * - Batch calls (drillcpp_sim_run, drillcpp_obs_run) check every row before
 *   processing any: on DRILLCPP_ERR_INVALID nothing has changed. On
 *   DRILLCPP_ERR_NUMERIC (the model produced a non-finite value) the rows
 *   before the failing one are valid, the failing and later rows are NaN, and
 *   the handle refuses further steps with DRILLCPP_ERR_STATE until reset.
 *
 * The text between the CDEF markers is read verbatim by the Python package
 * (cffi ABI mode), so it contains declarations and integer #defines only.
 */
#ifndef DRILLCPP_H
#define DRILLCPP_H

#include <stddef.h>

#include "drillcpp_version.h" /* DRILLCPP_VERSION_*, DRILLCPP_ABI_*: generated from meson.build */

/* DRILLCPP_BUILDING is defined only while the library itself is compiled. */
#if defined(_WIN32) || defined(__CYGWIN__)
#if defined(DRILLCPP_BUILDING)
#define DRILLCPP_API __declspec(dllexport)
#else
#define DRILLCPP_API __declspec(dllimport)
#endif
#elif defined(__GNUC__) && __GNUC__ >= 4
#define DRILLCPP_API __attribute__((visibility("default")))
#else
#define DRILLCPP_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* CDEF BEGIN */
/* Status codes */
#define DRILLCPP_OK 0
#define DRILLCPP_ERR_INVALID 1  /* an input value or argument is invalid */
#define DRILLCPP_ERR_NULL 2     /* a required pointer is NULL */
#define DRILLCPP_ERR_STATE 3    /* call not valid in the handle's state */
#define DRILLCPP_ERR_NOMEM 4    /* allocation failed */
#define DRILLCPP_ERR_INTERNAL 5 /* unexpected internal error (a bug) */
#define DRILLCPP_ERR_NUMERIC 6  /* the model produced a non-finite value (see the batch rule above) */

/* Case parameters (drillcpp_case_set / drillcpp_case_get) */
#define DRILLCPP_P_NORMAL_FORCE 0    /* 0 weight-only, 1 soft-string */
#define DRILLCPP_P_MUD_DENSITY 1     /* kg/m^3 */
#define DRILLCPP_P_MU_STATIC 2
#define DRILLCPP_P_MU_KINETIC 3
#define DRILLCPP_P_OMEGA_C 4         /* side-friction stick threshold, rad/s */
#define DRILLCPP_P_VISCOUS_DAMPING 5 /* k_t, 1/s */
#define DRILLCPP_P_TD_MODE 6         /* 0 PI, 1 prescribed speed, 2 prescribed motor torque, 3 impedance, 4 softtorque (ABI 1.3) */
#define DRILLCPP_P_TD_INERTIA 7      /* kg m^2 */
#define DRILLCPP_P_TD_KP 8           /* N m s/rad */
#define DRILLCPP_P_TD_KI 9           /* N m/rad */
#define DRILLCPP_P_TD_FILTER 10      /* set-point filter time constant, s; 0 = none */
#define DRILLCPP_P_CELLS 11          /* total cells; setting it clears CELL_SIZE */
#define DRILLCPP_P_CELL_SIZE 12      /* m; setting it clears CELLS */
#define DRILLCPP_P_SAMPLE 13         /* output sample interval, s */
#define DRILLCPP_P_BIT_A1 14         /* N */
#define DRILLCPP_P_BIT_A2 15         /* N m */
#define DRILLCPP_P_BIT_OMEGA_C 16    /* bit-rock regularisation threshold, rad/s */
#define DRILLCPP_P_BIT_DEPTH 17      /* MD of the bit at t = 0, m (default: string length) */
#define DRILLCPP_P_HOLE_DEPTH 18     /* MD of the hole bottom, m (default: never reached) */
#define DRILLCPP_P_GRAVITY 19        /* m/s^2 */
#define DRILLCPP_P_SSI_WINDOW 20     /* stick-slip index window, s */
/* Observer settings (docs/OBSERVER.md) */
#define DRILLCPP_P_OBS_MU_STATIC 21  /* initial estimate */
#define DRILLCPP_P_OBS_MU_KINETIC 22 /* initial estimate */
#define DRILLCPP_P_OBS_A1 23         /* initial estimate, N (> 0) */
#define DRILLCPP_P_OBS_A2 24         /* initial estimate, N m (> 0) */
#define DRILLCPP_P_OBS_INPUT 25      /* 1 (default): measured surface torque; 0: motor torque (with J_TD, noise-sensitive) */
#define DRILLCPP_P_OBS_CELLS 26      /* observer grid cells; 0 = the case's resolution */
#define DRILLCPP_P_OBS_TOP_REFLECTION 27 /* kappa in [0, 1): error reflection at the top */
#define DRILLCPP_P_OBS_INPUT_FILTER 28   /* s, first-order filter on measured speed and torque */
#define DRILLCPP_P_OBS_JUNCTION_GAIN 29  /* P1 */
#define DRILLCPP_P_OBS_ADAPT_TIME_MU 30  /* s, time constant of the mu laws */
#define DRILLCPP_P_OBS_ADAPT_TIME_BIT 31 /* s, time constant of the a1, a2 laws */
#define DRILLCPP_P_OBS_OMEGA_ON 32       /* rad/s: rotating above this top-drive speed */
#define DRILLCPP_P_OBS_ROP_ON 33         /* m/s: axial motion above this */
#define DRILLCPP_P_OBS_SETTLE 34         /* s on bottom before tuning a1, a2 */
#define DRILLCPP_P_OBS_EXCITATION_WINDOW 35 /* s */
#define DRILLCPP_P_OBS_EXCITATION_THRESHOLD 36 /* relative range of v/omega_b that separates a1 from a2 */
#define DRILLCPP_P_OBS_INERTIA_FILTER 37 /* s, motor-torque mode: filter of tau_m - J_TD d(omega)/dt */
#define DRILLCPP_P_OBS_MAX_GAP 38        /* s: a larger forward jump in time is refused (default 3600) */
#define DRILLCPP_P_OBS_DROPOUT_GAP 39    /* s: a larger interval between samples is a dropout (default 0.5) */
#define DRILLCPP_P_OBS_START 40          /* 0 auto, 1 rest, 2 steady: initial state (ABI 1.1; docs/OBSERVER.md) */
#define DRILLCPP_P_OBS_LOCKUP_TIME 41    /* s: model bit stuck this long under steady measured rotation = lock-up (ABI 1.1) */
#define DRILLCPP_P_DURATION 42           /* s: length of a run from the case (CLI, Python; ABI 1.2) */
/* ---- [bit] physical bit and depth-of-cut law (ABI 1.3; MODEL.md §12) ---- */
#define DRILLCPP_P_BIT_MODEL 43          /* 0 rate law, 1 depth-of-cut (needs AXIAL_ENABLED) */
#define DRILLCPP_P_BIT_RADIUS 44         /* m; NaN: not set (the rate law then takes BIT_A1, BIT_A2) */
#define DRILLCPP_P_BIT_EPS 45            /* intrinsic specific energy, Pa */
#define DRILLCPP_P_BIT_MU_GAMMA 46
#define DRILLCPP_P_BIT_WEAR_FLAT 47      /* m */
#define DRILLCPP_P_BIT_SIGMA 48          /* contact stress, Pa */
#define DRILLCPP_P_BIT_BLADES 49         /* N */
#define DRILLCPP_P_BIT_ZETA 50           /* cutting ratio zeta */
/* ---- [axial] coupled axial-torsional model (ABI 1.3; MODEL.md §12) ---- */
#define DRILLCPP_P_AXIAL_ENABLED 51      /* 0/1 */
#define DRILLCPP_P_AXIAL_DAMPING 52      /* k_a, 1/s */
#define DRILLCPP_P_AXIAL_TOP 53          /* 0 block velocity (ROP schedule), 1 autodriller */
#define DRILLCPP_P_AD_KP 54              /* autodriller gain, (m/s)/N */
#define DRILLCPP_P_AD_KI 55              /* autodriller gain, (m/s)/(N s) */
#define DRILLCPP_P_AD_MAX_ROP 56         /* m/s */
/* Stick-slip mitigation controllers (ABI 1.3; docs/CONTROLLERS.md) */
#define DRILLCPP_P_TD_IMPEDANCE 57       /* N m s/rad: the top's impedance Z; 0 (default): the top section's zeta */
#define DRILLCPP_P_TD_SPEED_LOOP 58      /* s: impedance mode's slow speed loop; 0 (default): two periods of the first mode */
#define DRILLCPP_P_TD_BAND 59            /* Hz: softtorque band-pass centre; 0 (default): the first torsional mode */
#define DRILLCPP_P_TD_BAND_Q 60          /* softtorque band-pass quality factor (default 0.3) */
#define DRILLCPP_P_TD_ENGAGE 61          /* s: plain PI before this time (default 0) */
#define DRILLCPP_P_OBS_SPLIT 62         /* 0 fit, 1 gradient: how a1 is split from a2 (ABI 1.9; docs/OBSERVER.md "The split from operating points") */
#define DRILLCPP_P_COUNT 63
/* Ids, case-file keys, units, defaults and bounds of every parameter are the
 * rows of one table (cpp/params.def; docs/CASE_FILE.md); the library checks
 * these ids against it at compile time. drillcpp_case_set checks the range
 * at once; relations between values are checked at *_create. */

/* Section parameters (drillcpp_case_set_section / drillcpp_case_get_section) */
#define DRILLCPP_SEC_LENGTH 0         /* m */
#define DRILLCPP_SEC_OD 1             /* outer diameter, m */
#define DRILLCPP_SEC_ID 2             /* inner diameter, m */
#define DRILLCPP_SEC_SHEAR_MODULUS 3  /* Pa */
#define DRILLCPP_SEC_DENSITY 4        /* kg/m^3 */
#define DRILLCPP_SEC_CONTACT_RADIUS 5 /* m; 0 (default): od/2 */
#define DRILLCPP_SEC_POLAR_MOMENT 6   /* m^4; 0 (default): from od and id */
#define DRILLCPP_SEC_AREA 7           /* m^2; 0 (default): from od and id */
#define DRILLCPP_SEC_YOUNGS_MODULUS 8 /* Pa, axial waves (ABI 1.3) */
#define DRILLCPP_SEC_COUNT 9

/* Case-file keys: the rows of the parameter table (ABI 1.2), for
 * drillcpp_key_text / drillcpp_key_value. */
#define DRILLCPP_KEYTEXT_TABLE 0   /* TOML table ("section" for [[section]]) */
#define DRILLCPP_KEYTEXT_KEY 1     /* TOML key */
#define DRILLCPP_KEYTEXT_UNIT 2    /* the key's unit ("" if dimensionless) */
#define DRILLCPP_KEYTEXT_DOC 3     /* one line of documentation */
#define DRILLCPP_KEYTEXT_CHOICES 4 /* "a|b|c" for an enum key (value = index), else "" */
#define DRILLCPP_KEYTEXT_HINT 5    /* the likely mistake named beyond the maximum (and the minimum: DRILLCPP_KEYFLAG_HINT_MIN) */
#define DRILLCPP_KEYTEXT_PRIMARY 6 /* for a field-unit spelling (DRILLCPP_KEYFLAG_ALT): the primary key */
#define DRILLCPP_KEYTEXT_SI_UNIT 7 /* the SI unit of the C value ("rad/s" for an rpm key) */
#define DRILLCPP_KEYVAL_DOMAIN 0   /* DRILLCPP_DOMAIN_* */
#define DRILLCPP_KEYVAL_ID 1       /* id in the domain (DRILLCPP_P_*, _SEC_*, _S_*) */
#define DRILLCPP_KEYVAL_SCALE 2    /* SI value of one key unit (SI = key value * scale) */
#define DRILLCPP_KEYVAL_DEFAULT 3  /* in the key's unit; NaN: required, or not set */
#define DRILLCPP_KEYVAL_MIN 4      /* in the key's unit (of the primary key's range) */
#define DRILLCPP_KEYVAL_MAX 5
#define DRILLCPP_KEYVAL_FLAGS 6    /* DRILLCPP_KEYFLAG_* bits */
#define DRILLCPP_DOMAIN_CASE 0     /* drillcpp_case_set, DRILLCPP_P_* */
#define DRILLCPP_DOMAIN_SECTION 1  /* drillcpp_case_set_section, DRILLCPP_SEC_* */
#define DRILLCPP_DOMAIN_SCHEDULE 2 /* drillcpp_case_set_schedule, DRILLCPP_S_* */
#define DRILLCPP_DOMAIN_FILE 3     /* read by the case-file loader only */
#define DRILLCPP_KEYFLAG_INT 1       /* a whole number */
#define DRILLCPP_KEYFLAG_ENUM 2      /* a string among DRILLCPP_KEYTEXT_CHOICES */
#define DRILLCPP_KEYFLAG_TEXT 4      /* a string (a path) */
#define DRILLCPP_KEYFLAG_SCHEDULE 8  /* a number or [[time_s, value], ...] */
#define DRILLCPP_KEYFLAG_OPEN_MIN 16 /* the minimum itself is excluded */
#define DRILLCPP_KEYFLAG_OPTIONAL 32 /* 0 or NaN means "not set" or "computed" */
#define DRILLCPP_KEYFLAG_ALT 64      /* a field-unit spelling of the primary key: never both */
#define DRILLCPP_KEYFLAG_LIST 128    /* a list of numbers */
#define DRILLCPP_KEYFLAG_HINT_MIN 256 /* DRILLCPP_KEYTEXT_HINT also applies below the minimum */
#define DRILLCPP_KEYFLAG_BOOL 512     /* a TOML boolean (true/false), value 0/1 (ABI 1.3) */

/* Schedules: piecewise linear in time, held before the first and after the last point */
#define DRILLCPP_S_SETPOINT 0 /* top-drive speed set point, rad/s (PI and speed modes) */
#define DRILLCPP_S_TORQUE 1   /* motor torque, N m (torque mode) */
#define DRILLCPP_S_ROP 2      /* block velocity, m/s, positive down */
#define DRILLCPP_S_WOB 3      /* weight on bit, N (acts on bottom) */
#define DRILLCPP_S_WOB_SETPOINT 4 /* autodriller surface-WOB set point, N (ABI 1.3) */

/* Output columns of one simulator sample */
#define DRILLCPP_COL_TIME 0
#define DRILLCPP_COL_OMEGA_TD 1
#define DRILLCPP_COL_TAU_MOTOR 2
#define DRILLCPP_COL_TAU_TOP 3
#define DRILLCPP_COL_OMEGA_BIT 4
#define DRILLCPP_COL_TAU_BIT 5
#define DRILLCPP_COL_ROP 6
#define DRILLCPP_COL_BIT_DEPTH 7
#define DRILLCPP_COL_ON_BOTTOM 8
#define DRILLCPP_COL_BIT_ANGLE 9
#define DRILLCPP_COL_SSI 10 /* NaN while the window's mean bit speed is below 0.01 rad/s */
#define DRILLCPP_COL_HOLE_DEPTH 11 /* NaN while no hole depth is set */
#define DRILLCPP_COL_WOB 12
/* Coupled axial-torsional outputs (ABI 1.3; with axial off: v_bit = ROP,
 * depth of cut NaN, hook load = static - WOB, contact = on bottom) */
#define DRILLCPP_COL_V_BIT 13          /* axial bit velocity, m/s */
#define DRILLCPP_COL_DEPTH_OF_CUT 14   /* d = N (x_b - surface), m; NaN without the depth-of-cut law */
#define DRILLCPP_COL_HOOK_LOAD 15      /* N: static buoyed weight - F(0) */
#define DRILLCPP_COL_BIT_CONTACT 16    /* 0/1: the bit touches the rock */
#define DRILLCPP_SIM_COLUMNS 17

/* Input columns of drillcpp_sim_run (one row per sample) */
#define DRILLCPP_IN_COMMAND 0 /* set point (rad/s) or motor torque (N m), by top-drive mode */
#define DRILLCPP_IN_ROP 1     /* m/s */
#define DRILLCPP_IN_WOB 2     /* N */
#define DRILLCPP_SIM_INPUTS 3
/* A column the caller does not provide (in_cols < DRILLCPP_SIM_INPUTS) takes
 * the schedule's value; a provided value must be finite. */

/* Node profiles (drillcpp_sim_profile) */
#define DRILLCPP_PROF_X 0            /* m from the top drive; junction nodes appear twice */
#define DRILLCPP_PROF_OMEGA 1        /* rad/s */
#define DRILLCPP_PROF_TAU 2          /* N m */
#define DRILLCPP_PROF_NORMAL_FORCE 3 /* N/m */
#define DRILLCPP_PROF_TENSION 4      /* N */
#define DRILLCPP_PROF_INCLINATION 5  /* rad */
#define DRILLCPP_PROF_MD 6           /* m */

/* Scalar information (drillcpp_sim_info) */
#define DRILLCPP_INFO_DT 0              /* internal step, s */
#define DRILLCPP_INFO_STEPS_PER_SAMPLE 1
#define DRILLCPP_INFO_NODES 2
#define DRILLCPP_INFO_CELLS 3
#define DRILLCPP_INFO_TRAVEL_TIME 4     /* sum L_i / c_i, s */
#define DRILLCPP_INFO_TIME 5            /* simulated time, s */
#define DRILLCPP_INFO_LENGTH 6          /* m */
#define DRILLCPP_INFO_BREAKOFF_TORQUE 7 /* static analysis: int mu_s r_o F_N dx, N m */
#define DRILLCPP_INFO_SLIDING_TORQUE 8  /* int mu_k r_o F_N dx, N m */
#define DRILLCPP_INFO_TWIST 9           /* twist at break-off, rad */
#define DRILLCPP_INFO_SECTIONS 10
#define DRILLCPP_INFO_AXIAL_NODES 11       /* nodes of the axial grid (0: axial off) (ABI 1.3) */
#define DRILLCPP_INFO_AXIAL_TRAVEL_TIME 12 /* sum L_i / c_a,i, s */
#define DRILLCPP_INFO_AXIAL_GRID_TIME 13   /* sum n_a,i dt: the grid's axial travel time, s */
#define DRILLCPP_INFO_AXIAL_ENERGY 14      /* sum (rho A v^2 / 2 + F^2 / (2 E A)) dx on the axial grid, J */
#define DRILLCPP_INFO_STATIC_HOOK_LOAD 15  /* sum w_b cos(theta) dx, N */
#define DRILLCPP_INFO_FIRST_MODE 16     /* first torsional mode, top held, bit free, rad/s (ABI 1.3) */
#define DRILLCPP_INFO_TD_IMPEDANCE 17   /* the top drive's impedance Z in use, N m s/rad (ABI 1.3) */

/* Observer measurement columns (one row per sample). NaN in an optional
 * channel (ROP and after) means "not provided"; NaN in speed or torque is a
 * dropout: the observer runs open loop for that sample and flags it. */
#define DRILLCPP_MEAS_TIME 0       /* s, non-decreasing; intervals may be irregular */
#define DRILLCPP_MEAS_OMEGA_TD 1   /* rad/s */
#define DRILLCPP_MEAS_TORQUE 2     /* N m: motor torque or surface torque (DRILLCPP_P_OBS_INPUT) */
#define DRILLCPP_MEAS_ROP 3        /* m/s (NaN: 0) */
#define DRILLCPP_MEAS_BIT_DEPTH 4  /* m (optional) */
#define DRILLCPP_MEAS_HOLE_DEPTH 5 /* m (optional) */
#define DRILLCPP_MEAS_WOB 6        /* N (optional) */
#define DRILLCPP_MEAS_ON_BOTTOM 7  /* 0/1 (optional; overrides the depths) */
#define DRILLCPP_MEAS_COLUMNS 8

/* Observer estimate columns */
#define DRILLCPP_EST_TIME 0
#define DRILLCPP_EST_OMEGA_TD 1
#define DRILLCPP_EST_OMEGA_BIT 2
#define DRILLCPP_EST_TAU_BIT 3
#define DRILLCPP_EST_BIT_ANGLE 4
#define DRILLCPP_EST_MU_STATIC 5
#define DRILLCPP_EST_MU_KINETIC 6
#define DRILLCPP_EST_A1 7
#define DRILLCPP_EST_A2 8
#define DRILLCPP_EST_PHASE 9       /* DRILLCPP_PHASE_* */
#define DRILLCPP_EST_ERROR 10      /* output error e = measured - estimated top speed, rad/s */
#define DRILLCPP_EST_VALID 11      /* 0 for a dropout sample */
#define DRILLCPP_EST_A1_EXCITED 12 /* 1 while v/omega_b varies enough to separate a1 from a2 */
#define DRILLCPP_EST_ON_BOTTOM 13
#define DRILLCPP_EST_TAU_TOP 14    /* estimated torque at the top of the string, N m */
#define DRILLCPP_EST_HEALTH 15     /* DRILLCPP_HEALTH_* (ABI 1.1) */
#define DRILLCPP_EST_FLAGS 16      /* DRILLCPP_FLAG_* bits active on this row (ABI 1.1) */
#define DRILLCPP_EST_MU_EXCITED 17 /* side friction adapting: 1 mu_kinetic (sliding), 2 mu_static (stuck or breaking free); 0 not observable (ABI 1.1) */
#define DRILLCPP_EST_A1_LO 18      /* a1's 90 % interval from the operating-point fit, N; NaN until it holds (ABI 1.9) */
#define DRILLCPP_EST_A1_HI 19
#define DRILLCPP_EST_A2_LO 20      /* a2's 90 % interval, N m (the level's a2 with the fit's a1 interval) */
#define DRILLCPP_EST_A2_HI 21
#define DRILLCPP_EST_SPLIT 22      /* -1: a1 from the gradient law (observer.split = gradient, or no fit yet); else the latest fit's DRILLCPP_OP_* status, 0 (OK): a1 pinned to it */
#define DRILLCPP_EST_MU_K_LO 23    /* mu_k's 90 % interval from the steady windows of rotation off bottom; NaN before three (ABI 1.9) */
#define DRILLCPP_EST_MU_K_HI 24
#define DRILLCPP_EST_COLUMNS 25

/* Health of an estimate row (ABI 1.1) */
#define DRILLCPP_HEALTH_OK 0       /* closed loop, adapting or settled */
#define DRILLCPP_HEALTH_DEGRADED 1 /* open loop (dropout, gap) or re-converging after one: do not trust yet */
#define DRILLCPP_HEALTH_LOST 2     /* the state was re-initialised (long gap, lock-up): estimates restart */

/* Flags of an estimate row and codes of observer events (ABI 1.1). A flag is
 * set while its condition holds; an event is logged when it first appears.
 * drillcpp_event_string names each. */
#define DRILLCPP_FLAG_SPEED_SCALE 1     /* speed implausibly high for the case: given in RPM? */
#define DRILLCPP_FLAG_TORQUE_SCALE 2    /* torque tiny against the string's friction: given in kN m? */
#define DRILLCPP_FLAG_TORQUE_SIGN 4     /* torque opposes the rotation: sign flipped? */
#define DRILLCPP_FLAG_ROP_SCALE 8       /* block velocity implausibly high: given in m/h? */
#define DRILLCPP_FLAG_DEAD_SPEED 16     /* speed channel frozen while the torque varies */
#define DRILLCPP_FLAG_NO_ON_BOTTOM 32   /* torque beyond what side friction can carry and no ROP/on-bottom data: bit cutting? */
#define DRILLCPP_FLAG_AT_BOUND 64       /* an estimate sits at its physical bound */
#define DRILLCPP_FLAG_LOCKUP 128        /* model lock-up detected: re-initialised from the measurements */
#define DRILLCPP_FLAG_OUTPUT_ERROR 256  /* persistent output error beyond 10 % of the measured speed */
#define DRILLCPP_FLAG_WARM_START 512    /* state initialised quasi-steady from the measurements */
#define DRILLCPP_FLAG_GAP 1024          /* a gap in time or a dropout */
#define DRILLCPP_FLAG_SPIKE 2048        /* a sample far beyond any physical change: replaced by the held value */
#define DRILLCPP_FLAG_MU_UNTUNED 4096   /* on bottom, side friction never tuned nor frozen as known */
#define DRILLCPP_FLAG_RESIDUAL 8192     /* persistent output-error oscillation: the model does not match the string */
#define DRILLCPP_FLAG_MU_S_UNSEEN 16384 /* static friction not seen yet (no sticking since the start): informational */
#define DRILLCPP_FLAG_WOB_SCALE 32768   /* WOB negative or beyond the string's weight in mud: hook load? unit? */

/* Estimation phases (paper §III.B) */
#define DRILLCPP_PHASE_IDLE 0
#define DRILLCPP_PHASE_OFF_BOTTOM_TUNING 1 /* tune mu_s, mu_k */
#define DRILLCPP_PHASE_AXIAL_MOTION 2      /* side friction frozen */
#define DRILLCPP_PHASE_ON_BOTTOM_SETTLING 3
#define DRILLCPP_PHASE_ON_BOTTOM_TUNING 4  /* tune a1, a2 */

/* Parameter groups for drillcpp_obs_freeze */
#define DRILLCPP_GROUP_SIDE_FRICTION 0
#define DRILLCPP_GROUP_BIT 1

typedef struct drillcpp_case drillcpp_case;
typedef struct drillcpp_sim drillcpp_sim;
typedef struct drillcpp_obs drillcpp_obs;

/* Version of the loaded library: major * 10000 + minor * 100 + patch. */
DRILLCPP_API int drillcpp_version_number(void);
/* "major.minor.patch"; static string owned by the library. */
DRILLCPP_API const char* drillcpp_version_string(void);
/* 1 if this library serves a caller built against ABI major.minor (same
 * major, library minor >= minor), else 0. */
DRILLCPP_API int drillcpp_abi_compatible(int major, int minor);
/* Static string naming a status code. */
DRILLCPP_API const char* drillcpp_status_string(int status);

/* ---- Case description ---- */
/* Creates an empty case with the table's defaults (allocates). *out receives the handle. */
DRILLCPP_API int drillcpp_case_create(drillcpp_case** out);
/* Reads a TOML case file (docs/CASE_FILE.md); a relative survey file is read
 * from the case file's directory. The whole case is validated. *out receives
 * a handle even when the file is refused (unless out is NULL or memory runs
 * out), so that drillcpp_case_errmsg(*out) can say why ("path:line: [table]
 * key = value unit ..."); the caller destroys it in both cases. (ABI 1.2) */
DRILLCPP_API int drillcpp_case_load_file(const char* path, drillcpp_case** out);
/* The same from TOML text (NUL-terminated, copied); a relative survey file
 * path is taken from the current directory. Messages name the source
 * "<string>". (ABI 1.2) */
DRILLCPP_API int drillcpp_case_load_string(const char* text, drillcpp_case** out);
DRILLCPP_API void drillcpp_case_destroy(drillcpp_case* c);
/* Message of the last failure on c (or of a failed drillcpp_sim_create). */
DRILLCPP_API const char* drillcpp_case_errmsg(const drillcpp_case* c);
/* The field the last failure on a handle names (ABI 1.8): "table.key" with
 * the key as written ("friction.mu_static", "drilling.wob_klbf"),
 * "section[i].key", "measurements[i].t_s", "inputs[i].rop_m_s"; "" when the
 * failure names no one value. Owned by the handle, valid as long as its
 * *_errmsg (until the next call on it); "" for a NULL handle. The other
 * handles' are drillcpp_sim_errfield, _obs_, _opfit_, _rig_errfield. */
DRILLCPP_API const char* drillcpp_case_errfield(const drillcpp_case* c);
/* Appends a section below the last one, with no values set (name may be
 * NULL; copied). *index (may be NULL) receives its index. Set its values
 * with drillcpp_case_set_section; length, od, id, shear modulus and density
 * are required (checked at *_create). */
DRILLCPP_API int drillcpp_case_add_section(drillcpp_case* c, const char* name, size_t* index);
/* One section value (DRILLCPP_SEC_*), SI; checked now for range. */
DRILLCPP_API int drillcpp_case_set_section(drillcpp_case* c, size_t index, int param, double value);
DRILLCPP_API int drillcpp_case_get_section(const drillcpp_case* c, size_t index, int param, double* value);
DRILLCPP_API int drillcpp_case_section_count(const drillcpp_case* c, size_t* n);
DRILLCPP_API int drillcpp_case_clear_sections(drillcpp_case* c);
/* Survey stations: n values each of MD (m), inclination (rad), azimuth (rad); copied. */
DRILLCPP_API int drillcpp_case_set_survey(drillcpp_case* c, size_t n, const double* md, const double* inclination,
                                          const double* azimuth);
/* Survey stations from a CSV file, columns by header name (md_m or md_ft,
 * inclination_deg, azimuth_deg; docs/CASE_FILE.md). (ABI 1.2) */
DRILLCPP_API int drillcpp_case_set_survey_file(drillcpp_case* c, const char* path);
/* The stations: *n receives their count; md, inclination, azimuth (each
 * capacity doubles, or all NULL to query the count) receive min(n, capacity)
 * values (m, rad, rad). (ABI 1.2) */
DRILLCPP_API int drillcpp_case_get_survey(const drillcpp_case* c, size_t capacity, double* md, double* inclination,
                                          double* azimuth, size_t* n);
/* Rock layers along the hole ([bit] formations, MODEL.md §8 "Formations"):
 * n layers, each from its top MD top_md[i] (m, strictly increasing) down to
 * the next, with intrinsic specific energy eps[i] (Pa, > 0) and contact stress
 * sigma[i] (Pa, >= 0) replacing the bit's; above the first top the bit's own
 * rock. The rate and depth-of-cut laws use the layer at the hole depth. Needs
 * the physical bit (checked at *_create). Copied; n = 0 clears. (ABI 1.4) */
DRILLCPP_API int drillcpp_case_set_formations(drillcpp_case* c, size_t n, const double* top_md, const double* eps,
                                              const double* sigma);
/* The layers: *n receives their count; top_md, eps, sigma (each capacity
 * doubles, or all NULL to query the count) receive min(n, capacity). (ABI 1.4) */
DRILLCPP_API int drillcpp_case_get_formations(const drillcpp_case* c, size_t capacity, double* top_md, double* eps,
                                              double* sigma, size_t* n);
DRILLCPP_API int drillcpp_case_set(drillcpp_case* c, int param, double value);
DRILLCPP_API int drillcpp_case_get(const drillcpp_case* c, int param, double* value);
/* n (time s, value) points, copied; times strictly increasing. */
DRILLCPP_API int drillcpp_case_set_schedule(drillcpp_case* c, int which, size_t n, const double* t,
                                            const double* value);
/* One value by its key (ABI 1.8): key is the row index of drillcpp_key_*
 * (any spelling: od_in, rop_ft_h), value in that key's unit (an enum key: the
 * choice's index; a boolean 0 or 1); section is the section's index for a
 * [[section]] key, else ignored. Checked now as the case-file loader checks
 * it (messages and the field name the key as given); a key of a group clears
 * the group's other side. A schedule key takes n (time s, value) points; a
 * scalar key n = 1 (t ignored); a [survey] list (md_m, md_ft, inclination_deg,
 * azimuth_deg) n values, the stations checked together at *_create. Other
 * list and text keys: DRILLCPP_ERR_INVALID (drillcpp_case_set_key_text,
 * drillcpp_case_set_formations). */
DRILLCPP_API int drillcpp_case_set_key(drillcpp_case* c, size_t key, size_t section, size_t n, const double* t,
                                       const double* value);
/* Checks the whole case as drillcpp_case_load_file does once every key is
 * read: each section, the relations between values (mu_kinetic <= mu_static,
 * the bit law, depths) and the observer's settings; *_create checks them
 * too. (ABI 1.8) */
DRILLCPP_API int drillcpp_case_validate(drillcpp_case* c);
/* A key given as text: an enum key's choice ("soft-string"), [survey] file
 * (read now), [[section]] name. A text for a numeric key is refused, with the
 * message a case file gets ("must be a number, got a string ..."). (ABI 1.8) */
DRILLCPP_API int drillcpp_case_set_key_text(drillcpp_case* c, size_t key, size_t section, const char* text);
/* The parameter table (ABI 1.2). drillcpp_param_info: the case-file key
 * ("table.key") of a DRILLCPP_P_* id and, in SI (the unit of the C value,
 * which for an rpm key is rad/s), its unit, default (NaN: not set) and valid
 * range; any output pointer may be NULL. Strings are static. */
DRILLCPP_API int drillcpp_param_info(int id, const char** key, const char** unit, double* default_value,
                                     double* min_value, double* max_value);
/* Every case-file key, i in [0, drillcpp_key_count()): text (static; NULL
 * for an unknown i or what) and values (DRILLCPP_KEYVAL_*). */
DRILLCPP_API size_t drillcpp_key_count(void);
DRILLCPP_API const char* drillcpp_key_text(size_t i, int what);
DRILLCPP_API int drillcpp_key_value(size_t i, int what, double* value);
/* Bit-rock parameters from bit and rock data, MODEL.md §8:
 * a1 = pi a^2 eps [N], a2 = mu gamma a^2 l sigma [N m]. */
DRILLCPP_API int drillcpp_bit_params(double radius, double specific_energy, double mu_gamma, double wear_flat,
                                     double contact_stress, double* a1, double* a2);
/* As drillcpp_bit_params, with the message of a refusal (the field, its value
 * and the rule) written into the caller's buffer msg of msg_size bytes,
 * truncated and always NUL-terminated; "" on success. msg may be NULL.
 * (ABI 1.6) Calls without a handle have no handle to keep a message: the
 * key-table calls (drillcpp_param_info, drillcpp_key_*) fail only for an
 * unknown id or selector (DRILLCPP_ERR_INVALID) or a NULL pointer
 * (DRILLCPP_ERR_NULL), which their status says in full. */
DRILLCPP_API int drillcpp_bit_params_msg(double radius, double specific_energy, double mu_gamma, double wear_flat,
                                         double contact_stress, double* a1, double* a2, char* msg, size_t msg_size);

/* ---- The parameter table's relations, tables, units and columns (ABI 1.8) ----
 * Static strings owned by the library; NULL for an unknown index or selector. */
/* Keys of one table that exclude each other (group i of drillcpp_group_count()):
 * giving a key of one side clears the other side's keys (drillcpp_case_set,
 * drillcpp_case_set_key); a case file with both is refused with the rule. */
#define DRILLCPP_GROUPTEXT_TABLE 0  /* the TOML table */
#define DRILLCPP_GROUPTEXT_FIRST 1  /* one side: primary keys, space separated (each stands for its spellings) */
#define DRILLCPP_GROUPTEXT_SECOND 2 /* the other side */
#define DRILLCPP_GROUPTEXT_RULE 3   /* the loader's message after "[table] " */
DRILLCPP_API size_t drillcpp_group_count(void);
DRILLCPP_API const char* drillcpp_group_text(size_t i, int what);
/* The tables of a case file, in order (i < drillcpp_table_count()). */
#define DRILLCPP_TABLETEXT_NAME 0 /* "section" (for [[section]]), "survey", ... */
#define DRILLCPP_TABLETEXT_DOC 1  /* one line */
DRILLCPP_API size_t drillcpp_table_count(void);
DRILLCPP_API const char* drillcpp_table_text(size_t i, int what);
/* A unit of a key's name ("rpm", "m/h", "in", "klbf", ...): its SI unit and the
 * SI value of one unit. DRILLCPP_ERR_INVALID for a unit that is SI already or unknown. */
DRILLCPP_API int drillcpp_unit_info(const char* unit, const char** si_unit, double* factor);
/* Column i of the rows of DRILLCPP_<kind>_* (kind "COL", "EST", "MEAS", "IN", "PROF"). */
#define DRILLCPP_COLTEXT_NAME 0  /* with its unit last: "omega_bit_rad_s" */
#define DRILLCPP_COLTEXT_UNIT 1  /* "rad/s" ("" if dimensionless) */
#define DRILLCPP_COLTEXT_DOC 2
#define DRILLCPP_COLTEXT_MACRO 3 /* the macro's suffix: "OMEGA_BIT" */
DRILLCPP_API const char* drillcpp_column_text(const char* kind, size_t i, int what);

/* ---- Simulator ---- */
/* Validates the case and builds a simulator at rest (allocates). On failure
 * *out is NULL and drillcpp_case_errmsg(c) names the field and the problem. */
DRILLCPP_API int drillcpp_sim_create(drillcpp_case* c, drillcpp_sim** out);
DRILLCPP_API void drillcpp_sim_destroy(drillcpp_sim* s);
DRILLCPP_API const char* drillcpp_sim_errmsg(const drillcpp_sim* s);
DRILLCPP_API const char* drillcpp_sim_errfield(const drillcpp_sim* h); /* ABI 1.8 */
/* Back to rest at t = 0, schedules restarted. */
DRILLCPP_API int drillcpp_sim_reset(drillcpp_sim* s);
/* Advances one output sample using the case's schedules; out holds out_cols
 * doubles (pass DRILLCPP_SIM_COLUMNS). */
DRILLCPP_API int drillcpp_sim_step(drillcpp_sim* s, double* out, size_t out_cols);
/* Advances n samples. inputs: NULL (use the schedules) or n rows of in_cols
 * doubles (DRILLCPP_IN_*), row-major, held over each sample; all rows are
 * checked before any step. out: n rows of out_cols doubles, row-major. */
DRILLCPP_API int drillcpp_sim_run(drillcpp_sim* s, size_t n, const double* inputs, size_t in_cols, double* out,
                                  size_t out_cols);
/* Number of profile nodes. */
DRILLCPP_API int drillcpp_sim_nodes(const drillcpp_sim* s, size_t* n);
/* Writes one profile (DRILLCPP_PROF_*) into out, which holds n doubles; n must
 * equal drillcpp_sim_nodes. */
DRILLCPP_API int drillcpp_sim_profile(const drillcpp_sim* s, int which, double* out, size_t n);
DRILLCPP_API int drillcpp_sim_info(const drillcpp_sim* s, int which, double* value);
/* Warnings about the case found at creation (one per line; "" if none), for
 * example a grid much finer than requested. Owned by the handle. (ABI 1.1) */
DRILLCPP_API const char* drillcpp_sim_warnings(const drillcpp_sim* s);

/* ---- Observer ---- */
/* Builds an observer from the case (its string, survey, friction model, top
 * drive inertia, bit threshold and the DRILLCPP_P_OBS_* settings); allocates.
 * On failure *out is NULL and drillcpp_case_errmsg(c) says why. */
DRILLCPP_API int drillcpp_obs_create(drillcpp_case* c, drillcpp_obs** out);
DRILLCPP_API void drillcpp_obs_destroy(drillcpp_obs* o);
DRILLCPP_API const char* drillcpp_obs_errmsg(const drillcpp_obs* o);
DRILLCPP_API const char* drillcpp_obs_errfield(const drillcpp_obs* h); /* ABI 1.8 */
/* Back to rest with the initial estimates; freezes are kept. */
DRILLCPP_API int drillcpp_obs_reset(drillcpp_obs* o);
/* The string follows the depth (ABI 1.10; docs/OBSERVER.md "The string follows
 * the depth"): rebuilds the observer's string with its bit at bit_depth m MD,
 * the case's top section lengthened or shortened by as much (a stand added
 * at a connection), the BHA and the sections below unchanged, the grid built
 * anew. The estimates (mu_s, mu_k, a1, a2), the phase, the operating points
 * and their formations, the mu_k windows, health and the clock carry over;
 * the string's state starts afresh and the next sample warm-starts it (call
 * it while the string is in slips or at rest). Allocates: not for the step
 * loop. A refused depth (no room for the top section, beyond the survey)
 * leaves the observer as it was. A checkpoint saved after it loads into an
 * observer of the same case moved to the same depth. The text of
 * drillcpp_obs_warnings is the new string's: a pointer it gave before is no
 * longer valid. */
DRILLCPP_API int drillcpp_obs_set_bit_depth(drillcpp_obs* o, double bit_depth);
/* One measurement row (meas_cols >= 3 doubles, DRILLCPP_MEAS_*; missing
 * optional columns are "not provided") in, one estimate row (est_cols
 * doubles, DRILLCPP_EST_*) out. A time that is not finite, goes backwards or
 * jumps forward by more than DRILLCPP_P_OBS_MAX_GAP is refused
 * (DRILLCPP_ERR_INVALID) and leaves the observer as it was.
 * For a live feed (ABI 1.5): the estimate needs only the string near the
 * top and near the bit, so update steps those two windows and leaves the
 * rest of the string for drillcpp_obs_prepare; call that after using the
 * estimate, before the next sample (update does it first otherwise).
 * Estimates and state are identical to drillcpp_obs_run's to the bit. */
DRILLCPP_API int drillcpp_obs_update(drillcpp_obs* o, const double* meas, size_t meas_cols, double* est,
                                     size_t est_cols);
/* n rows in, n rows out; the times of all rows are checked before any row is
 * processed. Each row does its whole work (nothing is left to prepare). */
DRILLCPP_API int drillcpp_obs_run(drillcpp_obs* o, size_t n, const double* meas, size_t meas_cols, double* est,
                                  size_t est_cols);
/* The work the last drillcpp_obs_update left: the rest of the string brought
 * to that sample's time. Nothing to do otherwise; allocates nothing; the
 * next update's latency is then the windows' alone. (ABI 1.5) */
DRILLCPP_API int drillcpp_obs_prepare(drillcpp_obs* o);
/* Freezes (1) or releases (0) a parameter group (DRILLCPP_GROUP_*). */
DRILLCPP_API int drillcpp_obs_freeze(drillcpp_obs* o, int group, int frozen);
DRILLCPP_API int drillcpp_obs_nodes(const drillcpp_obs* o, size_t* n);
/* DRILLCPP_PROF_X, _OMEGA, _TAU, _NORMAL_FORCE, _TENSION, _INCLINATION, _MD of the observer's model. */
DRILLCPP_API int drillcpp_obs_profile(const drillcpp_obs* o, int which, double* out, size_t n);
/* Sets the estimated state: omega and tau at every node (n = drillcpp_obs_nodes). */
DRILLCPP_API int drillcpp_obs_set_state(drillcpp_obs* o, const double* omega, const double* tau, size_t n);
/* Observer events so far (the last 256 are kept) and one of them: the time
 * and the DRILLCPP_FLAG_* code. (ABI 1.1) */
DRILLCPP_API int drillcpp_obs_event_count(const drillcpp_obs* o, size_t* n);
DRILLCPP_API int drillcpp_obs_event(const drillcpp_obs* o, size_t i, double* time, int* code);
/* Static description of a DRILLCPP_FLAG_* code. (ABI 1.1) */
DRILLCPP_API const char* drillcpp_event_string(int code);
/* Number of phase changes so far (the last 256 are kept) and one of them. */
DRILLCPP_API int drillcpp_obs_phase_count(const drillcpp_obs* o, size_t* n);
DRILLCPP_API int drillcpp_obs_phase_change(const drillcpp_obs* o, size_t i, double* time, int* phase);
/* Warnings about the observer's model (as drillcpp_sim_warnings). (ABI 1.1) */
DRILLCPP_API const char* drillcpp_obs_warnings(const drillcpp_obs* o);
/* Checkpoint (ABI 1.2). drillcpp_obs_save writes the observer's whole state
 * into the caller's buffer (size bytes); *written receives the checkpoint's
 * size; with buf NULL it only queries the size. No allocation on success.
 * drillcpp_obs_load restores a checkpoint into an observer built from the
 * same case and settings by a library of the same ABI; anything else (another
 * case, version, machine, a truncated buffer) is refused with a message and
 * leaves the observer unchanged; so is any changed byte (a checksum covers
 * the whole checkpoint) and any count or index out of range. Continuing from
 * a checkpoint gives outputs bit-identical to the uninterrupted run. Neither
 * call allocates on success (the handle keeps a spare state to read into).
 * The buffer stays the caller's. Format 4 since ABI 1.10 (formats 1 to 3
 * are refused with a message naming them; docs/ABI.md "Checkpoints"). */
DRILLCPP_API int drillcpp_obs_save(const drillcpp_obs* o, void* buf, size_t size, size_t* written);
/* Scalar information about an observer (ABI 1.2). */
#define DRILLCPP_OBS_INFO_STARTED 0   /* 1 once a sample was accepted (since create, reset or load) */
#define DRILLCPP_OBS_INFO_LAST_TIME 1 /* s: time of the last accepted sample (NaN before the first) */
#define DRILLCPP_OBS_INFO_DT 2        /* s: internal step */
#define DRILLCPP_OBS_INFO_BIT_DEPTH 3 /* m MD: where its string's bit hangs (the case's, or drillcpp_obs_set_bit_depth's; ABI 1.10) */
#define DRILLCPP_OBS_INFO_STRING_LENGTH 4 /* m: its string's length (ABI 1.10) */
DRILLCPP_API int drillcpp_obs_info(const drillcpp_obs* o, int which, double* value);
DRILLCPP_API int drillcpp_obs_load(drillcpp_obs* o, const void* buf, size_t size);

/* The string's side-friction torque per unit friction coefficient at a WOB
 * (N m): int r_o F_N(WOB) dx over the observer's string, every element
 * sliding (ABI 1.7). Torque on bit from surface torque alone is then
 * tau_surface - mu_k * this (docs/OPERATING_POINTS.md). wob in N, in
 * [0, the string's weight in mud]. No allocation. */
DRILLCPP_API int drillcpp_obs_string_torque(const drillcpp_obs* o, double wob, double* per_mu);
/* The observer's own operating points (observer.split = fit, docs/OBSERVER.md
 * "The split from operating points"; ABI 1.10): its steady windows, oldest
 * first, in DRILLCPP_OP_PT_* columns, and the formations its fit found, in
 * DRILLCPP_OP_OUT_* columns, as drillcpp_opfit_point(_count) and
 * drillcpp_opfit_formation(_count) give them for a drillcpp_opfit (a count of
 * 0 windows and 1 formation with observer.split = gradient). No allocation. */
DRILLCPP_API int drillcpp_obs_split_point_count(const drillcpp_obs* o, size_t* n);
DRILLCPP_API int drillcpp_obs_split_point(const drillcpp_obs* o, size_t i, double* out, size_t cols);
DRILLCPP_API int drillcpp_obs_split_formation_count(const drillcpp_obs* o, size_t* n);
DRILLCPP_API int drillcpp_obs_split_formation(const drillcpp_obs* o, size_t i, double* out, size_t cols);

/* ---- Operating points: the bit-rock law across operating levels (ABI 1.7) ----
 * tau_b = a2 + a1 V / omega fitted on the means of steady on-bottom windows
 * (V, RPM and WOB held), for data at any rate (docs/OPERATING_POINTS.md).
 * Independent of the observer: feed it torque on bit from any source. */
typedef struct drillcpp_opfit drillcpp_opfit;
/* Settings by id (drillcpp_opfit_set; each resets the fit). */
#define DRILLCPP_OP_P_WINDOW 0        /* s, length of a window (20) */
#define DRILLCPP_OP_P_STEADY_REL 1    /* max change of V and of omega between a window's halves / mean (0.03) */
#define DRILLCPP_OP_P_WOB_DRIFT_REL 2 /* max WOB change between a window's halves / its mean (0.03) */
#define DRILLCPP_OP_P_LEVEL_REL 3     /* windows closer than this share of V/omega are one level (0.02) */
#define DRILLCPP_OP_P_MIN_LEVELS 4    /* levels needed for the split (2) */
#define DRILLCPP_OP_P_MIN_SPAN 5      /* (max - min) / mean of the levels' V/omega needed (0.15) */
#define DRILLCPP_OP_P_DEPTH_SPAN 6    /* m, only windows this close to the newest one's depth (1e9) */
#define DRILLCPP_OP_P_BIT_RADIUS 7    /* m, for eps = a1 / (pi a^2) (0: eps NaN) */
#define DRILLCPP_OP_P_CONFIDENCE 8    /* of the intervals: 0.90, 0.95 or 0.99 (0.90) */
#define DRILLCPP_OP_P_TORQUE_CV_MAX 9 /* max std / mean of the torque on bit in a window; beyond it the window is stick-slip, no point (0.4; 0.3 in ABI 1.9) */
#define DRILLCPP_OP_P_CHANGE_REL 10   /* a window whose torque on bit departs from its formation's law by more than this share starts a change, later ones beyond half of it go on (0.10; 0: no formation changes; ABI 1.10) */
#define DRILLCPP_OP_P_CHANGE_POINTS 11 /* departing windows in a row, on one side, that make a new formation (2; ABI 1.10) */
#define DRILLCPP_OP_P_COUNT 12
/* Input columns of drillcpp_opfit_run (one row per sample) */
#define DRILLCPP_OP_IN_TIME 0      /* s, increasing */
#define DRILLCPP_OP_IN_ROP 1       /* m/s, block velocity */
#define DRILLCPP_OP_IN_OMEGA 2     /* rad/s, bit or surface speed */
#define DRILLCPP_OP_IN_TAU_BIT 3   /* N m, torque on bit */
#define DRILLCPP_OP_IN_ON_BOTTOM 4 /* 1 on bottom, 0 off */
#define DRILLCPP_OP_IN_DEPTH 5     /* m, bit depth (NaN: unknown) */
#define DRILLCPP_OP_IN_WOB 6       /* N (NaN: not logged) */
#define DRILLCPP_OP_IN_COLUMNS 7
/* Output columns of drillcpp_opfit_result */
#define DRILLCPP_OP_OUT_STATUS 0   /* DRILLCPP_OP_OK or why not identifiable (drillcpp_opfit_status_text) */
#define DRILLCPP_OP_OUT_POINTS 1   /* steady windows in the fit */
#define DRILLCPP_OP_OUT_LEVELS 2   /* levels of V/omega among them */
#define DRILLCPP_OP_OUT_SPAN 3     /* (max - min) / mean of the levels' V/omega */
#define DRILLCPP_OP_OUT_A1 4       /* N, with its interval _LO, _HI (NaN when none can be given) */
#define DRILLCPP_OP_OUT_A1_LO 5
#define DRILLCPP_OP_OUT_A1_HI 6
#define DRILLCPP_OP_OUT_A2 7       /* N m */
#define DRILLCPP_OP_OUT_A2_LO 8
#define DRILLCPP_OP_OUT_A2_HI 9
#define DRILLCPP_OP_OUT_EPS 10     /* Pa, a1 / (pi a^2) */
#define DRILLCPP_OP_OUT_EPS_LO 11
#define DRILLCPP_OP_OUT_EPS_HI 12
#define DRILLCPP_OP_OUT_FORMATION 13 /* which formation the fit is of: 0 the first, +1 at each change (ABI 1.10; docs/OPERATING_POINTS.md "Formation boundaries") */
#define DRILLCPP_OP_OUT_TOP 14       /* m, that formation's top (NaN for the first), within _TOP_LO, _TOP_HI */
#define DRILLCPP_OP_OUT_TOP_LO 15
#define DRILLCPP_OP_OUT_TOP_HI 16
#define DRILLCPP_OP_OUT_COLUMNS 17
#define DRILLCPP_OP_OK 0
#define DRILLCPP_OP_NO_POINTS 1
#define DRILLCPP_OP_ONE_LEVEL 2
#define DRILLCPP_OP_NARROW_SPAN 3
#define DRILLCPP_OP_UNPHYSICAL 4  /* a1 or a2 negative (ABI 1.9): the values are given, not trusted */
#define DRILLCPP_OP_STICK_SLIP 5  /* no point yet: the windows on bottom were in stick-slip (ABI 1.9) */
/* Point columns of drillcpp_opfit_point */
#define DRILLCPP_OP_PT_X 0         /* V / omega (m/rad) */
#define DRILLCPP_OP_PT_TAU 1       /* N m, mean torque on bit */
#define DRILLCPP_OP_PT_DEPTH 2     /* m */
#define DRILLCPP_OP_PT_WOB 3       /* N */
#define DRILLCPP_OP_PT_TIME 4      /* s, end of the window */
#define DRILLCPP_OP_PT_DEPTH_FIRST 5 /* m, the window's first and last depth (ABI 1.10) */
#define DRILLCPP_OP_PT_DEPTH_LAST 6
#define DRILLCPP_OP_PT_DEPARTURE 7   /* its torque's departure from its formation's law when it came, a share (NaN: not told; ABI 1.10) */
#define DRILLCPP_OP_PT_OUTLIER 8     /* 1: it departed alone, no change followed: left out of every fit (ABI 1.10) */
#define DRILLCPP_OP_PT_COLUMNS 9
/* Creates a fit with the default settings (allocates). */
DRILLCPP_API int drillcpp_opfit_create(drillcpp_opfit** out);
DRILLCPP_API void drillcpp_opfit_destroy(drillcpp_opfit* f);
DRILLCPP_API const char* drillcpp_opfit_errmsg(const drillcpp_opfit* f);
DRILLCPP_API const char* drillcpp_opfit_errfield(const drillcpp_opfit* h); /* ABI 1.8 */
DRILLCPP_API int drillcpp_opfit_set(drillcpp_opfit* f, int param, double value);
DRILLCPP_API int drillcpp_opfit_get(const drillcpp_opfit* f, int param, double* value);
/* n samples of cols values (DRILLCPP_OP_IN_*; missing columns are NaN).
 * Rows whose time does not increase are refused before any is used. No allocation. */
DRILLCPP_API int drillcpp_opfit_run(drillcpp_opfit* f, size_t n, const double* rows, size_t cols);
/* The fit now, into cols values (DRILLCPP_OP_OUT_*; beyond them NaN). No allocation. */
DRILLCPP_API int drillcpp_opfit_result(const drillcpp_opfit* f, double* out, size_t cols);
/* Point i, oldest first, of drillcpp_opfit_point_count (the newest 256 are kept). */
DRILLCPP_API int drillcpp_opfit_point_count(const drillcpp_opfit* f, size_t* n);
DRILLCPP_API int drillcpp_opfit_point(const drillcpp_opfit* f, size_t i, double* out, size_t cols);
DRILLCPP_API int drillcpp_opfit_reset(drillcpp_opfit* f);
/* Formations found so far and kept (1 + changes, the newest 32), and the fit of
 * formation i, oldest first, over its points still kept, into cols values
 * (DRILLCPP_OP_OUT_*; the last is drillcpp_opfit_result's). No allocation. (ABI 1.10) */
DRILLCPP_API int drillcpp_opfit_formation_count(const drillcpp_opfit* f, size_t* n);
DRILLCPP_API int drillcpp_opfit_formation(const drillcpp_opfit* f, size_t i, double* out, size_t cols);
/* Static text of a DRILLCPP_OP_OUT_STATUS value (NULL for an unknown one). */
DRILLCPP_API const char* drillcpp_opfit_status_text(int status);
/* ---- Rig state and depth tracking (ABI 1.7; docs/RIGSTATE.md) ---- */
/* Input columns of one log row (caller-sized: missing columns and NaN values
 * are "not logged") */
#define DRILLCPP_RIG_IN_TIME 0        /* s; a non-finite time gives an unknown row */
#define DRILLCPP_RIG_IN_BLOCK_POS 1   /* m, block height (up positive) */
#define DRILLCPP_RIG_IN_HOOK_LOAD 2   /* N */
#define DRILLCPP_RIG_IN_RPM 3         /* surface rotation speed, rad/s */
#define DRILLCPP_RIG_IN_TORQUE 4      /* surface torque, N m (read, not used: see RIGSTATE.md) */
#define DRILLCPP_RIG_IN_FLOW_IN 5     /* m^3/s */
#define DRILLCPP_RIG_IN_SPP 6         /* standpipe pressure, Pa (flow when neither flow nor strokes are logged) */
#define DRILLCPP_RIG_IN_PUMP_RATE 7   /* pump strokes per second, all pumps (flow when flow in is not logged) */
#define DRILLCPP_RIG_IN_BIT_DEPTH 8   /* m MD; NaN: tracked from the block position */
#define DRILLCPP_RIG_IN_HOLE_DEPTH 9  /* m MD; NaN: the deepest bit depth reached */
#define DRILLCPP_RIG_INPUTS 10
/* Output columns */
#define DRILLCPP_RIG_OUT_TIME 0
#define DRILLCPP_RIG_OUT_STATE 1        /* DRILLCPP_RIG_STATE_* */
#define DRILLCPP_RIG_OUT_WITS 2         /* WITS activity code: 2 drilling, 3 connection, 4 reaming, 7 circulating/conditioning, 8 trip in, 9 trip out, 0 undefined */
#define DRILLCPP_RIG_OUT_BIT_DEPTH 3    /* m MD, logged or tracked */
#define DRILLCPP_RIG_OUT_HOLE_DEPTH 4   /* m MD, logged or tracked */
#define DRILLCPP_RIG_OUT_IN_SLIPS 5     /* 0/1; NaN: no hook load or block weight not known yet */
#define DRILLCPP_RIG_OUT_ON_BOTTOM 6    /* 0/1; NaN: no depth */
#define DRILLCPP_RIG_OUT_BIT_SPEED 7    /* m/s, positive down (deeper); NaN: not known */
#define DRILLCPP_RIG_OUT_BLOCK_WEIGHT 8 /* N: the empty-block hook load in use; NaN: not known yet */
#define DRILLCPP_RIG_OUTPUTS 9
/* States */
#define DRILLCPP_RIG_STATE_UNKNOWN 0
#define DRILLCPP_RIG_STATE_ROTATING_ON_BOTTOM 1  /* drilling, rotary */
#define DRILLCPP_RIG_STATE_SLIDING 2             /* on bottom, flow, no rotation, bit advancing */
#define DRILLCPP_RIG_STATE_ROTATING_OFF_BOTTOM 3 /* rotating off bottom, block still */
#define DRILLCPP_RIG_STATE_REAMING 4             /* rotating, flow, block moving, off bottom */
#define DRILLCPP_RIG_STATE_CIRCULATING 5         /* flow, no rotation, block still (or on bottom not advancing) */
#define DRILLCPP_RIG_STATE_IN_SLIPS 6            /* connection: hook load near the empty block's */
#define DRILLCPP_RIG_STATE_TRIPPING_IN 7
#define DRILLCPP_RIG_STATE_TRIPPING_OUT 8
#define DRILLCPP_RIG_STATE_STATIONARY 9          /* hanging, no rotation, no flow, block still */
#define DRILLCPP_RIG_STATES 10
/* Settings (drillcpp_rig_set / drillcpp_rig_get), SI; defaults in docs/RIGSTATE.md */
#define DRILLCPP_RIG_P_BLOCK_WEIGHT 0      /* N, hook load of the empty block; NaN (default): learned */
#define DRILLCPP_RIG_P_SLIPS_MARGIN 1      /* N: in slips below block weight + margin (default 80 kN) */
#define DRILLCPP_RIG_P_ON_BOTTOM_TOL 2     /* m: on bottom within this of the hole depth (default 0.3) */
#define DRILLCPP_RIG_P_FLOW_ON 3           /* m^3/s: flowing above (default 100 L/min) */
#define DRILLCPP_RIG_P_PUMP_ON 4           /* strokes/s: flowing above (default 5 spm) */
#define DRILLCPP_RIG_P_SPP_ON 5            /* Pa: flowing above (default 1 MPa) */
#define DRILLCPP_RIG_P_RPM_ON 6            /* rad/s: rotating above (default 5 rpm) */
#define DRILLCPP_RIG_P_BLOCK_SPEED 7       /* m/s: the bit moving above (default 0.03) */
#define DRILLCPP_RIG_P_DEBOUNCE 8          /* rows a new state must last before it is reported (default 2) */
#define DRILLCPP_RIG_P_SPEED_WINDOW 9      /* s: bit speed over this window (default 3) */
#define DRILLCPP_RIG_P_ADVANCE_TIME 10     /* s: sliding while the hole deepened within this (default 60) */
#define DRILLCPP_RIG_P_INITIAL_BIT_DEPTH 11 /* m: start of depth tracking; NaN (default): the log's first hole depth, else 0 */
#define DRILLCPP_RIG_P_MAX_ROP 12         /* m/s: tracked hole deepens no faster (default 0.05 = 180 m/h) */
#define DRILLCPP_RIG_P_COUNT 13

typedef struct drillcpp_rig drillcpp_rig;

/* A rig-state detector with the default settings (allocates). */
DRILLCPP_API int drillcpp_rig_create(drillcpp_rig** out);
DRILLCPP_API void drillcpp_rig_destroy(drillcpp_rig* r);
DRILLCPP_API const char* drillcpp_rig_errmsg(const drillcpp_rig* r);
DRILLCPP_API const char* drillcpp_rig_errfield(const drillcpp_rig* h); /* ABI 1.8 */
/* One setting (DRILLCPP_RIG_P_*), checked now: the message names the setting,
 * the value and the likely mistake. NaN un-sets BLOCK_WEIGHT and
 * INITIAL_BIT_DEPTH. Takes effect from the next row. */
DRILLCPP_API int drillcpp_rig_set(drillcpp_rig* r, int param, double value);
DRILLCPP_API int drillcpp_rig_get(const drillcpp_rig* r, int param, double* value);
/* The setting's key (as in docs/RIGSTATE.md) and SI unit; static strings. */
DRILLCPP_API int drillcpp_rig_param_info(int param, const char** key, const char** unit, double* default_value);
/* Back to the start (settings kept). */
DRILLCPP_API int drillcpp_rig_reset(drillcpp_rig* r);
/* One row in (in_cols doubles, DRILLCPP_RIG_IN_*), one row out (out_cols
 * doubles, DRILLCPP_RIG_OUT_*). A time before the last row's is refused
 * (DRILLCPP_ERR_INVALID) and changes nothing. Never allocates. */
DRILLCPP_API int drillcpp_rig_update(drillcpp_rig* r, const double* in, size_t in_cols, double* out,
                                     size_t out_cols);
/* n rows, row-major; every time is checked before any row is processed. */
DRILLCPP_API int drillcpp_rig_run(drillcpp_rig* r, size_t n, const double* in, size_t in_cols, double* out,
                                  size_t out_cols);
/* Static name of a state ("rotating_on_bottom"; NULL for an unknown code) and
 * its WITS activity code (-1 for an unknown code). */
DRILLCPP_API const char* drillcpp_rig_state_string(int state);
DRILLCPP_API int drillcpp_rig_state_wits(int state);

/* ---- The string at a bit depth (docs/OPERATING_POINTS.md "The string
 * follows the depth") ----
 * The case's string with its top section lengthened (or shortened) so the
 * bit hangs at another depth (a stand is added at each connection), in the
 * case's survey, mud and normal-force model: the steady loads a log is
 * compared with at each depth. No run state. */
typedef struct drillcpp_string drillcpp_string;
/* Output columns of drillcpp_string_loads */
#define DRILLCPP_STR_LENGTH 0          /* m, the string's length at that bit depth */
#define DRILLCPP_STR_TORQUE_PER_MU 1   /* N m per unit mu: int r_o F_N ds, rotating, at the WOB */
#define DRILLCPP_STR_DRAG_PER_RAD_S 2  /* N m per rad/s: the whole string's viscous drag */
#define DRILLCPP_STR_HANGING 3         /* N: effective tension at the top, rotating (no axial friction), less WOB */
#define DRILLCPP_STR_PICK_UP 4         /* N: the same moving up with axial friction mu_axial */
#define DRILLCPP_STR_SLACK_OFF 5       /* N: the same moving down */
#define DRILLCPP_STR_COLUMNS 6
#define DRILLCPP_STR_INFO_CASE_BIT_DEPTH 0 /* m MD: the case's own bit depth */
#define DRILLCPP_STR_INFO_MIN_BIT_DEPTH 1  /* m MD: the shallowest bit depth (top section at zero length) */
/* Allocates; on failure *out is NULL and drillcpp_case_errmsg(c) says why. The
 * handle copies what it needs: c may be destroyed after. */
DRILLCPP_API int drillcpp_string_create(drillcpp_case* c, drillcpp_string** out);
DRILLCPP_API void drillcpp_string_destroy(drillcpp_string* s);
DRILLCPP_API const char* drillcpp_string_errmsg(const drillcpp_string* s);
DRILLCPP_API const char* drillcpp_string_errfield(const drillcpp_string* s); /* bit_depth, wob or mu_axial */
/* The loads with the bit at bit_depth m MD and wob N on it (0 off bottom),
 * pick-up and slack-off at axial friction mu_axial; cols doubles into out
 * (caller-sized: beyond DRILLCPP_STR_COLUMNS, NaN). Allocates (not for a
 * real-time step: tabulate over depth). */
DRILLCPP_API int drillcpp_string_loads(const drillcpp_string* s, double bit_depth, double wob, double mu_axial,
                                       double* out, size_t cols);
DRILLCPP_API int drillcpp_string_info(const drillcpp_string* s, int which, double* v);
/* CDEF END */

#ifdef __cplusplus
}
#endif

#endif /* DRILLCPP_H */
