// The C ABI layer: handles, status codes, per-handle messages, and the single
// try/catch boundary per call so that no exception reaches C.
#include <cmath>
#include <cstring>
#include <memory>
#include <new>
#include <string>

#include "../include/drillcpp.h"
#include "case_spec.hpp"
#include "errors.hpp"
#include "observer.hpp"
#include "simulator.hpp"

using namespace drillcpp;

struct drillcpp_case {
  CaseSpec spec;
  ObserverParams obs;
  std::string err;
};

struct drillcpp_obs {
  drillcpp_obs(const CaseSpec& s, const ObserverParams& p) : obs(s, p) {}
  Observer obs;
  std::string err;
};

struct drillcpp_sim {
  explicit drillcpp_sim(const CaseSpec& s) : sim(s) {}
  Simulator sim;
  std::string err;
};

namespace {

// Runs f(); maps exceptions to a status and stores the message in `err`.
// std::string assignment may allocate, but only on the error path.
template <class F>
int guarded(std::string* err, F&& f) {
  try {
    return f();
  } catch (const InputError& e) {
    if (err) *err = e.what();
    return DRILLCPP_ERR_INVALID;
  } catch (const std::bad_alloc&) {
    if (err) *err = "out of memory";
    return DRILLCPP_ERR_NOMEM;
  } catch (const std::exception& e) {
    if (err) *err = std::string("internal error: ") + e.what();
    return DRILLCPP_ERR_INTERNAL;
  } catch (...) {
    if (err) *err = "internal error: unknown exception";
    return DRILLCPP_ERR_INTERNAL;
  }
}

int fail(std::string& err, int code, const char* msg) {
  err = msg;
  return code;
}

// The first `n` values of an output row must be finite: a case that passed
// validation but overflows is reported, never returned as numbers.
bool finite_row(const double* row, int n) {
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(row[k])) return false;
  return true;
}

int nonfinite(std::string& err, double t) {
  err = "the model produced non-finite values at t = " + fmt_num(t) +
        " s; the case is outside what the model can represent (check magnitudes and units)";
  return DRILLCPP_ERR_STATE;
}

// Builds a handle from the case; a failure leaves *out NULL and the message in the case.
template <class H, class... Args>
int create(drillcpp_case* c, H** out, const Args*... args) {
  if (!out) return DRILLCPP_ERR_NULL;
  *out = nullptr;
  if (!c) return DRILLCPP_ERR_NULL;
  return guarded(&c->err, [&] {
    *out = new H(*args...);
    return DRILLCPP_OK;
  });
}

const char* kParamNames[DRILLCPP_P_COUNT] = {
    "friction.normal_force", "friction.mud_density_kg_m3", "friction.mu_static", "friction.mu_kinetic",
    "friction.omega_threshold_rad_s", "friction.viscous_damping_1_s", "top_drive.mode",
    "top_drive.inertia_kg_m2", "top_drive.kp_Nm_s_rad", "top_drive.ki_Nm_rad", "top_drive.setpoint_filter_s",
    "numerics.cells", "numerics.cell_size_m", "numerics.sample_s", "bit.a1_N", "bit.a2_Nm",
    "bit.omega_threshold_rad_s", "drilling.bit_depth_m", "drilling.hole_depth_m", "gravity_m_s2",
    "drilling.ssi_window_s", "observer.mu_static", "observer.mu_kinetic", "observer.a1_N", "observer.a2_Nm",
    "observer.input", "observer.cells", "observer.top_reflection", "observer.input_filter_s",
    "observer.junction_gain", "observer.adapt_time_mu_s", "observer.adapt_time_bit_s", "observer.rpm_on_threshold",
    "observer.rop_threshold_m_s", "observer.settle_s", "observer.excitation_window_s",
    "observer.excitation_threshold", "observer.inertia_filter_s"};

double* param_ref(drillcpp_case& c, int p) {
  CaseSpec& s = c.spec;
  ObserverParams& o = c.obs;
  switch (p) {
    case DRILLCPP_P_OBS_MU_STATIC: return &o.mu_static;
    case DRILLCPP_P_OBS_MU_KINETIC: return &o.mu_kinetic;
    case DRILLCPP_P_OBS_A1: return &o.a1;
    case DRILLCPP_P_OBS_A2: return &o.a2;
    case DRILLCPP_P_OBS_TOP_REFLECTION: return &o.top_reflection;
    case DRILLCPP_P_OBS_INPUT_FILTER: return &o.input_filter_s;
    case DRILLCPP_P_OBS_JUNCTION_GAIN: return &o.junction_gain;
    case DRILLCPP_P_OBS_ADAPT_TIME_MU: return &o.adapt_time_mu_s;
    case DRILLCPP_P_OBS_ADAPT_TIME_BIT: return &o.adapt_time_bit_s;
    case DRILLCPP_P_OBS_RPM_ON: return &o.rpm_on;
    case DRILLCPP_P_OBS_ROP_ON: return &o.rop_on;
    case DRILLCPP_P_OBS_SETTLE: return &o.settle_s;
    case DRILLCPP_P_OBS_EXCITATION_WINDOW: return &o.excitation_window_s;
    case DRILLCPP_P_OBS_EXCITATION_THRESHOLD: return &o.excitation_threshold;
    case DRILLCPP_P_OBS_INERTIA_FILTER: return &o.inertia_filter_s;
    case DRILLCPP_P_MUD_DENSITY: return &s.mud_density;
    case DRILLCPP_P_MU_STATIC: return &s.mu_static;
    case DRILLCPP_P_MU_KINETIC: return &s.mu_kinetic;
    case DRILLCPP_P_OMEGA_C: return &s.omega_c;
    case DRILLCPP_P_VISCOUS_DAMPING: return &s.viscous_damping;
    case DRILLCPP_P_TD_INERTIA: return &s.top_drive.inertia;
    case DRILLCPP_P_TD_KP: return &s.top_drive.kp;
    case DRILLCPP_P_TD_KI: return &s.top_drive.ki;
    case DRILLCPP_P_TD_FILTER: return &s.top_drive.filter_s;
    case DRILLCPP_P_CELL_SIZE: return &s.grid.cell_size;
    case DRILLCPP_P_SAMPLE: return &s.grid.sample_s;
    case DRILLCPP_P_BIT_A1: return &s.bit.a1;
    case DRILLCPP_P_BIT_A2: return &s.bit.a2;
    case DRILLCPP_P_BIT_OMEGA_C: return &s.bit.omega_c;
    case DRILLCPP_P_BIT_DEPTH: return &s.bit_depth;
    case DRILLCPP_P_HOLE_DEPTH: return &s.hole_depth;
    case DRILLCPP_P_GRAVITY: return &s.gravity;
    case DRILLCPP_P_SSI_WINDOW: return &s.ssi_window_s;
    default: return nullptr;
  }
}

}  // namespace

extern "C" {

int drillcpp_version_number(void) { return DRILLCPP_VERSION_NUMBER; }
const char* drillcpp_version_string(void) { return "0.1.0"; }

const char* drillcpp_status_string(int status) {
  switch (status) {
    case DRILLCPP_OK: return "ok";
    case DRILLCPP_ERR_INVALID: return "invalid input";
    case DRILLCPP_ERR_NULL: return "null pointer";
    case DRILLCPP_ERR_STATE: return "invalid state";
    case DRILLCPP_ERR_NOMEM: return "out of memory";
    case DRILLCPP_ERR_INTERNAL: return "internal error";
    default: return "unknown status";
  }
}

int drillcpp_case_create(drillcpp_case** out) {
  if (!out) return DRILLCPP_ERR_NULL;
  *out = nullptr;
  return guarded(nullptr, [&] {
    *out = new drillcpp_case();
    return DRILLCPP_OK;
  });
}

void drillcpp_case_destroy(drillcpp_case* c) { delete c; }

const char* drillcpp_case_errmsg(const drillcpp_case* c) { return c ? c->err.c_str() : "case handle is NULL"; }

int drillcpp_case_add_section(drillcpp_case* c, const char* name, double length, double od, double id,
                              double shear_modulus, double density, double contact_radius, double polar_moment,
                              double area) {
  if (!c) return DRILLCPP_ERR_NULL;
  return guarded(&c->err, [&] {
    SectionSpec s;
    s.name = name ? name : "";
    s.length = length; s.od = od; s.id = id; s.shear_modulus = shear_modulus; s.density = density;
    s.contact_radius = contact_radius; s.polar_moment = polar_moment; s.area = area;
    validate_section(c->spec.sections.size(), s);  // now, so the message points at this call
    c->spec.sections.push_back(s);
    return DRILLCPP_OK;
  });
}

int drillcpp_case_clear_sections(drillcpp_case* c) {
  if (!c) return DRILLCPP_ERR_NULL;
  c->spec.sections.clear();
  return DRILLCPP_OK;
}

int drillcpp_case_set_survey(drillcpp_case* c, size_t n, const double* md, const double* inc, const double* azi) {
  if (!c) return DRILLCPP_ERR_NULL;
  if (n > 0 && (!md || !inc || !azi)) return fail(c->err, DRILLCPP_ERR_NULL, "survey: a station array is NULL");
  return guarded(&c->err, [&] {
    std::vector<double> m(md, md + n), i(inc, inc + n), a(azi, azi + n);
    Survey check(m, i, a);  // validate now
    c->spec.survey_md = std::move(m);
    c->spec.survey_inc = std::move(i);
    c->spec.survey_azi = std::move(a);
    return DRILLCPP_OK;
  });
}

int drillcpp_case_set(drillcpp_case* c, int p, double v) {
  if (!c) return DRILLCPP_ERR_NULL;
  return guarded(&c->err, [&] {
    if (p < 0 || p >= DRILLCPP_P_COUNT) throw InputError("unknown case parameter " + std::to_string(p));
    const std::string name = kParamNames[p];
    require_finite(name, v);
    CaseSpec& s = c->spec;
    switch (p) {
      case DRILLCPP_P_NORMAL_FORCE:
        if (v != 0 && v != 1) throw InputError(name + " must be 0 (weight-only) or 1 (soft-string), got " + fmt_num(v));
        s.normal_force = static_cast<NormalForceModel>(static_cast<int>(v));
        return DRILLCPP_OK;
      case DRILLCPP_P_TD_MODE:
        if (v != 0 && v != 1 && v != 2)
          throw InputError(name + " must be 0 (pi), 1 (speed) or 2 (torque), got " + fmt_num(v));
        s.top_drive.mode = static_cast<TopDriveMode>(static_cast<int>(v));
        return DRILLCPP_OK;
      case DRILLCPP_P_CELLS:
        if (v < 1 || v > 2e6 || v != std::floor(v))
          throw InputError(name + " must be a whole number in [1, 2e6], got " + fmt_num(v));
        s.grid.cells = static_cast<int>(v);
        s.grid.cell_size = 0;
        return DRILLCPP_OK;
      case DRILLCPP_P_CELL_SIZE:
        require_positive(name, v);
        s.grid.cell_size = v;
        s.grid.cells = 0;
        return DRILLCPP_OK;
      case DRILLCPP_P_OBS_INPUT:
        if (v != 0 && v != 1) throw InputError(name + " must be 0 (motor torque) or 1 (surface torque), got " + fmt_num(v));
        c->obs.input = static_cast<ObsInput>(static_cast<int>(v));
        return DRILLCPP_OK;
      case DRILLCPP_P_OBS_CELLS:
        if (v < 0 || v > 2e6 || v != std::floor(v))
          throw InputError(name + " must be a whole number in [0, 2e6], got " + fmt_num(v));
        c->obs.cells = static_cast<int>(v);
        return DRILLCPP_OK;
      default:
        *param_ref(*c, p) = v;  // range checks at sim/observer creation
        return DRILLCPP_OK;
    }
  });
}

int drillcpp_case_get(const drillcpp_case* c, int p, double* v) {
  if (!c || !v) return DRILLCPP_ERR_NULL;
  drillcpp_case& cc = const_cast<drillcpp_case&>(*c);
  const CaseSpec& s = c->spec;
  switch (p) {
    case DRILLCPP_P_NORMAL_FORCE: *v = static_cast<int>(s.normal_force); return DRILLCPP_OK;
    case DRILLCPP_P_TD_MODE: *v = static_cast<int>(s.top_drive.mode); return DRILLCPP_OK;
    case DRILLCPP_P_CELLS: *v = s.grid.cells; return DRILLCPP_OK;
    case DRILLCPP_P_OBS_INPUT: *v = static_cast<int>(c->obs.input); return DRILLCPP_OK;
    case DRILLCPP_P_OBS_CELLS: *v = c->obs.cells; return DRILLCPP_OK;
    default: {
      double* r = param_ref(cc, p);
      if (!r) return DRILLCPP_ERR_INVALID;
      *v = *r;
      return DRILLCPP_OK;
    }
  }
}

int drillcpp_case_set_schedule(drillcpp_case* c, int which, size_t n, const double* t, const double* v) {
  if (!c) return DRILLCPP_ERR_NULL;
  return guarded(&c->err, [&] {
    static const char* names[] = {"top_drive.setpoint", "top_drive.torque", "drilling.rop", "drilling.wob"};
    if (which < 0 || which > 3) throw InputError("unknown schedule " + std::to_string(which));
    Schedule s(names[which], t, v, n);
    switch (which) {
      case DRILLCPP_S_SETPOINT: c->spec.setpoint = std::move(s); break;
      case DRILLCPP_S_TORQUE: c->spec.torque = std::move(s); break;
      case DRILLCPP_S_ROP: c->spec.rop = std::move(s); break;
      default: c->spec.wob = std::move(s); break;
    }
    return DRILLCPP_OK;
  });
}

int drillcpp_bit_params(double radius, double eps, double mu_gamma, double l, double sigma, double* a1, double* a2) {
  if (!a1 || !a2) return DRILLCPP_ERR_NULL;
  std::string err;
  return guarded(&err, [&] {
    require_positive("bit.radius_m", radius);
    require_positive("bit.specific_energy_Pa", eps);
    require_nonnegative("bit.mu_gamma", mu_gamma);
    require_nonnegative("bit.wear_flat_m", l);
    require_nonnegative("bit.contact_stress_Pa", sigma);
    *a1 = bit_a1(radius, eps);
    *a2 = bit_a2(radius, mu_gamma, 1.0, l, sigma);
    return DRILLCPP_OK;
  });
}

int drillcpp_sim_create(drillcpp_case* c, drillcpp_sim** out) { return create(c, out, c ? &c->spec : nullptr); }

void drillcpp_sim_destroy(drillcpp_sim* s) { delete s; }

const char* drillcpp_sim_errmsg(const drillcpp_sim* s) { return s ? s->err.c_str() : "simulator handle is NULL"; }

int drillcpp_sim_reset(drillcpp_sim* s) {
  if (!s) return DRILLCPP_ERR_NULL;
  s->sim.reset();
  return DRILLCPP_OK;
}

int drillcpp_sim_step(drillcpp_sim* s, double* out) { return drillcpp_sim_run(s, 1, nullptr, out); }

int drillcpp_sim_run(drillcpp_sim* s, size_t n, const double* in, double* out) {
  if (!s) return DRILLCPP_ERR_NULL;
  if (!out && n > 0) return fail(s->err, DRILLCPP_ERR_NULL, "run: output array is NULL");
  if (in) {
    static const char* names[] = {"command", "rop", "wob"};
    for (size_t i = 0; i < n * DRILLCPP_SIM_INPUTS; ++i) {
      const double v = in[i];
      const size_t col = i % DRILLCPP_SIM_INPUTS;
      if (!std::isfinite(v) || (col == DRILLCPP_IN_WOB && v < 0) || (col == DRILLCPP_IN_ROP && std::abs(v) > 1)) {
        // Error path only: building the message may allocate.
        return guarded(&s->err, [&]() -> int {
          throw InputError("run: inputs[" + std::to_string(i / DRILLCPP_SIM_INPUTS) + "]." + names[col] + " = " +
                           fmt_num(v) + (std::isfinite(v) ? " is out of range" : " is not finite"));
        });
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    double* row = out + i * DRILLCPP_SIM_COLUMNS;
    s->sim.step(in ? in + i * DRILLCPP_SIM_INPUTS : nullptr, row);
    if (!finite_row(row, DRILLCPP_COL_SSI)) return nonfinite(s->err, row[DRILLCPP_COL_TIME]);
  }
  return DRILLCPP_OK;
}

int drillcpp_sim_nodes(const drillcpp_sim* s, size_t* n) {
  if (!s || !n) return DRILLCPP_ERR_NULL;
  *n = static_cast<size_t>(s->sim.grid().nodes);
  return DRILLCPP_OK;
}

namespace {
// Profiles of a model (shared by the simulator and the observer handles).
int write_profile(std::string& err, const Model& m, const WaveSolver& w, int which, double* out, size_t n) {
  if (!out) return fail(err, DRILLCPP_ERR_NULL, "profile: output array is NULL");
  if (n != static_cast<size_t>(m.grid.nodes))
    return fail(err, DRILLCPP_ERR_INVALID, "profile: n must equal the node count (*_nodes)");
  Eigen::Map<Eigen::ArrayXd> o(out, static_cast<Eigen::Index>(n));
  switch (which) {
    case DRILLCPP_PROF_X:
      for (const Section& s : m.sections)
        for (int j = 0; j <= s.cells; ++j) out[s.first_node + j] = s.x_top + j * s.dx;
      break;
    case DRILLCPP_PROF_OMEGA: w.omega_profile(out); break;
    case DRILLCPP_PROF_TAU: w.tau_profile(out); break;
    case DRILLCPP_PROF_NORMAL_FORCE: o = m.nf.force(); break;
    case DRILLCPP_PROF_TENSION: o = m.nf.tension(); break;
    case DRILLCPP_PROF_INCLINATION: o = m.nf.inclination(); break;
    case DRILLCPP_PROF_MD: o = m.nf.md(); break;
    default: return fail(err, DRILLCPP_ERR_INVALID, "profile: unknown profile id");
  }
  return DRILLCPP_OK;
}
}  // namespace

int drillcpp_sim_profile(drillcpp_sim* s, int which, double* out, size_t n) {
  if (!s) return DRILLCPP_ERR_NULL;
  return write_profile(s->err, s->sim.model(), s->sim.solver(), which, out, n);
}

int drillcpp_sim_info(drillcpp_sim* s, int which, double* v) {
  if (!s || !v) return DRILLCPP_ERR_NULL;
  const Grid& g = s->sim.grid();
  switch (which) {
    case DRILLCPP_INFO_DT: *v = g.dt; break;
    case DRILLCPP_INFO_STEPS_PER_SAMPLE: *v = g.steps_per_sample; break;
    case DRILLCPP_INFO_NODES: *v = g.nodes; break;
    case DRILLCPP_INFO_CELLS: *v = g.nodes - static_cast<double>(s->sim.sections().size()); break;
    case DRILLCPP_INFO_TRAVEL_TIME: *v = g.travel_time; break;
    case DRILLCPP_INFO_TIME: *v = s->sim.time(); break;
    case DRILLCPP_INFO_LENGTH: *v = g.length; break;
    case DRILLCPP_INFO_BREAKOFF_TORQUE: *v = s->sim.static_analysis().breakoff_torque; break;
    case DRILLCPP_INFO_SLIDING_TORQUE: *v = s->sim.static_analysis().sliding_torque; break;
    case DRILLCPP_INFO_TWIST: *v = s->sim.static_analysis().twist; break;
    case DRILLCPP_INFO_SECTIONS: *v = static_cast<double>(s->sim.sections().size()); break;
    default: return fail(s->err, DRILLCPP_ERR_INVALID, "info: unknown info id");
  }
  return DRILLCPP_OK;
}

int drillcpp_obs_create(drillcpp_case* c, drillcpp_obs** out) {
  return create(c, out, c ? &c->spec : nullptr, c ? &c->obs : nullptr);
}

void drillcpp_obs_destroy(drillcpp_obs* o) { delete o; }

const char* drillcpp_obs_errmsg(const drillcpp_obs* o) { return o ? o->err.c_str() : "observer handle is NULL"; }

int drillcpp_obs_reset(drillcpp_obs* o) {
  if (!o) return DRILLCPP_ERR_NULL;
  o->obs.reset();
  return DRILLCPP_OK;
}

int drillcpp_obs_update(drillcpp_obs* o, const double* meas, double* est) { return drillcpp_obs_run(o, 1, meas, est); }

int drillcpp_obs_run(drillcpp_obs* o, size_t n, const double* meas, double* est) {
  if (!o) return DRILLCPP_ERR_NULL;
  if (n > 0 && (!meas || !est)) return fail(o->err, DRILLCPP_ERR_NULL, "observer run: an array is NULL");
  // Times first, so a bad batch changes nothing. The checks allocate nothing
  // unless they fail (the message).
  return guarded(&o->err, [&] {
    double prev = -INFINITY;
    for (size_t i = 0; i < n; ++i) {
      const double t = meas[i * DRILLCPP_MEAS_COLUMNS + DRILLCPP_MEAS_TIME];
      if (i == 0) o->obs.check_time(t);
      else if (!std::isfinite(t) || t < prev)
        throw InputError("measurements[" + std::to_string(i) + "].t_s = " + fmt_num(t) +
                         (std::isfinite(t) ? " goes backwards" : " is not finite"));
      prev = t;
    }
    for (size_t i = 0; i < n; ++i) {
      double* row = est + i * DRILLCPP_EST_COLUMNS;
      o->obs.update(meas + i * DRILLCPP_MEAS_COLUMNS, row);
      if (!finite_row(row, DRILLCPP_EST_PHASE)) return nonfinite(o->err, row[DRILLCPP_EST_TIME]);
    }
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_freeze(drillcpp_obs* o, int group, int frozen) {
  if (!o) return DRILLCPP_ERR_NULL;
  if (group != DRILLCPP_GROUP_SIDE_FRICTION && group != DRILLCPP_GROUP_BIT)
    return fail(o->err, DRILLCPP_ERR_INVALID, "freeze: unknown parameter group");
  o->obs.freeze(group, frozen != 0);
  return DRILLCPP_OK;
}

int drillcpp_obs_nodes(const drillcpp_obs* o, size_t* n) {
  if (!o || !n) return DRILLCPP_ERR_NULL;
  *n = static_cast<size_t>(o->obs.model().grid.nodes);
  return DRILLCPP_OK;
}

int drillcpp_obs_profile(drillcpp_obs* o, int which, double* out, size_t n) {
  if (!o) return DRILLCPP_ERR_NULL;
  return write_profile(o->err, o->obs.model(), o->obs.solver(), which, out, n);
}

int drillcpp_obs_set_state(drillcpp_obs* o, const double* omega, const double* tau, size_t n) {
  if (!o) return DRILLCPP_ERR_NULL;
  if (!omega || !tau) return fail(o->err, DRILLCPP_ERR_NULL, "set_state: an array is NULL");
  const WaveSolver& w = o->obs.solver();
  if (n != static_cast<size_t>(w.nodes()))
    return fail(o->err, DRILLCPP_ERR_INVALID, "set_state: n must equal the node count (drillcpp_obs_nodes)");
  for (size_t k = 0; k < n; ++k)
    if (!std::isfinite(omega[k]) || !std::isfinite(tau[k]))
      return fail(o->err, DRILLCPP_ERR_INVALID, "set_state: omega and tau must be finite");
  Eigen::Map<const Eigen::ArrayXd> om(omega, n), ta(tau, n);
  WaveSolver& ws = o->obs.solver_mut();
  // alpha = omega + tau/zeta, beta = omega - tau/zeta (no temporaries)
  ws.alpha_mut() = om + ta / ws.zeta_profile();
  ws.beta_mut() = om - ta / ws.zeta_profile();
  return DRILLCPP_OK;
}

int drillcpp_obs_phase_count(const drillcpp_obs* o, size_t* n) {
  if (!o || !n) return DRILLCPP_ERR_NULL;
  *n = static_cast<size_t>(o->obs.phase_changes());
  return DRILLCPP_OK;
}

int drillcpp_obs_phase_change(drillcpp_obs* o, size_t i, double* time, int* phase) {
  if (!o) return DRILLCPP_ERR_NULL;
  if (!time || !phase) return fail(o->err, DRILLCPP_ERR_NULL, "phase_change: an output pointer is NULL");
  const size_t count = static_cast<size_t>(o->obs.phase_changes());
  const size_t kept = std::min<size_t>(count, Observer::kLogSize);
  if (i < count - kept || i >= count) return fail(o->err, DRILLCPP_ERR_INVALID, "phase_change: index not kept");
  const PhaseChange& pc = o->obs.phase_change(static_cast<int>(i));
  *time = pc.time;
  *phase = static_cast<int>(pc.phase);
  return DRILLCPP_OK;
}

}  // extern "C"
