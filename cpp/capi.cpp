// The C ABI layer: handles, status codes, per-handle messages, and the single
// try/catch boundary per call so that no exception reaches C: every entry
// point that can throw (a message built on an error path allocates, so can
// throw std::bad_alloc; the core throws InputError) runs inside guarded();
// the rest (version, status and key-table lookups, destroy, errmsg) neither
// allocate nor throw. tests/cpp/test_nomem.cpp calls every error path with
// malloc failing.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <new>
#include <string>

#include "../include/drillcpp.h"
#include "operating_points.hpp"
#include "case_loader.hpp"
#include "checkpoint.hpp"
#include "case_spec.hpp"
#include "errors.hpp"
#include "observer.hpp"
#include "params.hpp"
#include "rig_state.hpp"
#include "survey_csv.hpp"
#include "simulator.hpp"
#include "string_at_depth.hpp"

using namespace drillcpp;

// The header's numbers are the core's enums (a mismatch does not compile).
static_assert(kColTime == DRILLCPP_COL_TIME && kColOmegaTD == DRILLCPP_COL_OMEGA_TD &&
                  kColTauMotor == DRILLCPP_COL_TAU_MOTOR && kColTauTop == DRILLCPP_COL_TAU_TOP &&
                  kColOmegaBit == DRILLCPP_COL_OMEGA_BIT && kColTauBit == DRILLCPP_COL_TAU_BIT &&
                  kColRop == DRILLCPP_COL_ROP && kColBitDepth == DRILLCPP_COL_BIT_DEPTH &&
                  kColOnBottom == DRILLCPP_COL_ON_BOTTOM && kColBitAngle == DRILLCPP_COL_BIT_ANGLE &&
                  kColSSI == DRILLCPP_COL_SSI && kColHoleDepth == DRILLCPP_COL_HOLE_DEPTH && kColWob == DRILLCPP_COL_WOB &&
                  kColVBit == DRILLCPP_COL_V_BIT && kColDepthOfCut == DRILLCPP_COL_DEPTH_OF_CUT &&
                  kColHookLoad == DRILLCPP_COL_HOOK_LOAD && kColBitContact == DRILLCPP_COL_BIT_CONTACT &&
                  kSimColumns == DRILLCPP_SIM_COLUMNS,
              "DRILLCPP_COL_* differ from SimColumn");
static_assert(kInCommand == DRILLCPP_IN_COMMAND && kInRop == DRILLCPP_IN_ROP && kInWob == DRILLCPP_IN_WOB &&
                  kSimInputs == DRILLCPP_SIM_INPUTS,
              "DRILLCPP_IN_* differ from SimInput");
static_assert(kMeasTime == DRILLCPP_MEAS_TIME && kMeasOmega == DRILLCPP_MEAS_OMEGA_TD &&
                  kMeasTorque == DRILLCPP_MEAS_TORQUE && kMeasRop == DRILLCPP_MEAS_ROP &&
                  kMeasBitDepth == DRILLCPP_MEAS_BIT_DEPTH && kMeasHoleDepth == DRILLCPP_MEAS_HOLE_DEPTH &&
                  kMeasWob == DRILLCPP_MEAS_WOB && kMeasOnBottom == DRILLCPP_MEAS_ON_BOTTOM &&
                  kMeasColumns == DRILLCPP_MEAS_COLUMNS,
              "DRILLCPP_MEAS_* differ from MeasColumn");
static_assert(kEstTime == DRILLCPP_EST_TIME && kEstOmegaTD == DRILLCPP_EST_OMEGA_TD &&
                  kEstOmegaBit == DRILLCPP_EST_OMEGA_BIT && kEstTauBit == DRILLCPP_EST_TAU_BIT &&
                  kEstBitAngle == DRILLCPP_EST_BIT_ANGLE && kEstMuS == DRILLCPP_EST_MU_STATIC &&
                  kEstMuK == DRILLCPP_EST_MU_KINETIC && kEstA1 == DRILLCPP_EST_A1 && kEstA2 == DRILLCPP_EST_A2 &&
                  kEstPhase == DRILLCPP_EST_PHASE && kEstError == DRILLCPP_EST_ERROR && kEstValid == DRILLCPP_EST_VALID &&
                  kEstA1Excited == DRILLCPP_EST_A1_EXCITED && kEstOnBottom == DRILLCPP_EST_ON_BOTTOM &&
                  kEstTauTop == DRILLCPP_EST_TAU_TOP && kEstHealth == DRILLCPP_EST_HEALTH &&
                  kEstFlags == DRILLCPP_EST_FLAGS && kEstMuExcited == DRILLCPP_EST_MU_EXCITED &&
                  kEstA1Lo == DRILLCPP_EST_A1_LO && kEstA2Hi == DRILLCPP_EST_A2_HI && kEstSplit == DRILLCPP_EST_SPLIT &&
                  kEstMuKLo == DRILLCPP_EST_MU_K_LO && kEstMuKHi == DRILLCPP_EST_MU_K_HI &&
                  kEstColumns == DRILLCPP_EST_COLUMNS,
              "DRILLCPP_EST_* differ from EstColumn");
static_assert(kFlagSpeedScale == DRILLCPP_FLAG_SPEED_SCALE && kFlagTorqueScale == DRILLCPP_FLAG_TORQUE_SCALE &&
                  kFlagTorqueSign == DRILLCPP_FLAG_TORQUE_SIGN && kFlagRopScale == DRILLCPP_FLAG_ROP_SCALE &&
                  kFlagDeadSpeed == DRILLCPP_FLAG_DEAD_SPEED && kFlagNoOnBottom == DRILLCPP_FLAG_NO_ON_BOTTOM &&
                  kFlagAtBound == DRILLCPP_FLAG_AT_BOUND && kFlagLockup == DRILLCPP_FLAG_LOCKUP &&
                  kFlagOutputError == DRILLCPP_FLAG_OUTPUT_ERROR && kFlagWarmStart == DRILLCPP_FLAG_WARM_START &&
                  kFlagGap == DRILLCPP_FLAG_GAP && kFlagSpike == DRILLCPP_FLAG_SPIKE &&
                  kFlagMuUntuned == DRILLCPP_FLAG_MU_UNTUNED && kFlagResidual == DRILLCPP_FLAG_RESIDUAL &&
                  kFlagMuSUnseen == DRILLCPP_FLAG_MU_S_UNSEEN && kFlagWobScale == DRILLCPP_FLAG_WOB_SCALE,
              "DRILLCPP_FLAG_* differ from Flag");
static_assert(static_cast<int>(Health::Ok) == DRILLCPP_HEALTH_OK &&
                  static_cast<int>(Health::Degraded) == DRILLCPP_HEALTH_DEGRADED &&
                  static_cast<int>(Health::Lost) == DRILLCPP_HEALTH_LOST,
              "DRILLCPP_HEALTH_* differ from Health");
static_assert(static_cast<int>(Phase::Idle) == DRILLCPP_PHASE_IDLE &&
                  static_cast<int>(Phase::OffBottomTuning) == DRILLCPP_PHASE_OFF_BOTTOM_TUNING &&
                  static_cast<int>(Phase::AxialMotion) == DRILLCPP_PHASE_AXIAL_MOTION &&
                  static_cast<int>(Phase::OnBottomSettling) == DRILLCPP_PHASE_ON_BOTTOM_SETTLING &&
                  static_cast<int>(Phase::OnBottomTuning) == DRILLCPP_PHASE_ON_BOTTOM_TUNING,
              "DRILLCPP_PHASE_* differ from Phase");
static_assert(kGroupSideFriction == DRILLCPP_GROUP_SIDE_FRICTION && kGroupBit == DRILLCPP_GROUP_BIT,
              "DRILLCPP_GROUP_* differ from ParamGroup");

static_assert(kRigInTime == DRILLCPP_RIG_IN_TIME && kRigInBlockPos == DRILLCPP_RIG_IN_BLOCK_POS &&
                  kRigInHookLoad == DRILLCPP_RIG_IN_HOOK_LOAD && kRigInRpm == DRILLCPP_RIG_IN_RPM &&
                  kRigInTorque == DRILLCPP_RIG_IN_TORQUE && kRigInFlowIn == DRILLCPP_RIG_IN_FLOW_IN &&
                  kRigInSpp == DRILLCPP_RIG_IN_SPP && kRigInPumpRate == DRILLCPP_RIG_IN_PUMP_RATE &&
                  kRigInBitDepth == DRILLCPP_RIG_IN_BIT_DEPTH && kRigInHoleDepth == DRILLCPP_RIG_IN_HOLE_DEPTH &&
                  kRigInputs == DRILLCPP_RIG_INPUTS,
              "DRILLCPP_RIG_IN_* differ from RigIn");
static_assert(kRigOutTime == DRILLCPP_RIG_OUT_TIME && kRigOutState == DRILLCPP_RIG_OUT_STATE &&
                  kRigOutWits == DRILLCPP_RIG_OUT_WITS && kRigOutBitDepth == DRILLCPP_RIG_OUT_BIT_DEPTH &&
                  kRigOutHoleDepth == DRILLCPP_RIG_OUT_HOLE_DEPTH && kRigOutInSlips == DRILLCPP_RIG_OUT_IN_SLIPS &&
                  kRigOutOnBottom == DRILLCPP_RIG_OUT_ON_BOTTOM && kRigOutBitSpeed == DRILLCPP_RIG_OUT_BIT_SPEED &&
                  kRigOutBlockWeight == DRILLCPP_RIG_OUT_BLOCK_WEIGHT && kRigOutputs == DRILLCPP_RIG_OUTPUTS,
              "DRILLCPP_RIG_OUT_* differ from RigOut");
static_assert(kRigUnknown == DRILLCPP_RIG_STATE_UNKNOWN && kRigRotatingOnBottom == DRILLCPP_RIG_STATE_ROTATING_ON_BOTTOM &&
                  kRigSliding == DRILLCPP_RIG_STATE_SLIDING &&
                  kRigRotatingOffBottom == DRILLCPP_RIG_STATE_ROTATING_OFF_BOTTOM &&
                  kRigReaming == DRILLCPP_RIG_STATE_REAMING && kRigCirculating == DRILLCPP_RIG_STATE_CIRCULATING &&
                  kRigInSlips == DRILLCPP_RIG_STATE_IN_SLIPS && kRigTrippingIn == DRILLCPP_RIG_STATE_TRIPPING_IN &&
                  kRigTrippingOut == DRILLCPP_RIG_STATE_TRIPPING_OUT && kRigStationary == DRILLCPP_RIG_STATE_STATIONARY &&
                  kRigStates == DRILLCPP_RIG_STATES,
              "DRILLCPP_RIG_STATE_* differ from RigStateCode");
static_assert(kRigPBlockWeight == DRILLCPP_RIG_P_BLOCK_WEIGHT && kRigPSlipsMargin == DRILLCPP_RIG_P_SLIPS_MARGIN &&
                  kRigPOnBottomTol == DRILLCPP_RIG_P_ON_BOTTOM_TOL && kRigPFlowOn == DRILLCPP_RIG_P_FLOW_ON &&
                  kRigPPumpOn == DRILLCPP_RIG_P_PUMP_ON && kRigPSppOn == DRILLCPP_RIG_P_SPP_ON &&
                  kRigPRpmOn == DRILLCPP_RIG_P_RPM_ON && kRigPBlockSpeed == DRILLCPP_RIG_P_BLOCK_SPEED &&
                  kRigPDebounce == DRILLCPP_RIG_P_DEBOUNCE && kRigPSpeedWindow == DRILLCPP_RIG_P_SPEED_WINDOW &&
                  kRigPAdvanceTime == DRILLCPP_RIG_P_ADVANCE_TIME &&
                  kRigPInitialBitDepth == DRILLCPP_RIG_P_INITIAL_BIT_DEPTH && kRigPMaxRop == DRILLCPP_RIG_P_MAX_ROP &&
                  kRigParams == DRILLCPP_RIG_P_COUNT,
              "DRILLCPP_RIG_P_* differ from RigParam");

// Every handle keeps the message of its last failure and the field it names
// (InputError::field, "" if none). `err` is mutable so that read-only calls
// (const handles) can still report why they failed. Assigning a message
// clears the field: only an InputError carries one.
struct HandleError {
  std::string msg, field;
  HandleError& operator=(std::string m) {
    msg = std::move(m);
    field.clear();
    return *this;
  }
  const char* c_str() const { return msg.c_str(); }
};

struct drillcpp_case {
  CaseSpec spec;
  ObserverParams obs;
  mutable HandleError err;
};

struct drillcpp_obs {
  drillcpp_obs(const CaseSpec& s, const ObserverParams& p)
      : spec(s), now(s), params(p), obs(s, p), restoring(obs), fn_scratch(Eigen::ArrayXd::Zero(obs.model().grid.nodes)) {}
  CaseSpec spec;          // the case it was built from (drillcpp_obs_set_bit_depth moves its bit from there)
  CaseSpec now;           // the case of its string now (spec, or spec at the last drillcpp_obs_set_bit_depth)
  ObserverParams params;
  Observer obs;
  // drillcpp_obs_load reads into this copy and only then copies it over obs
  // (a refused checkpoint leaves obs as it was); both have the same sizes,
  // so the copies allocate nothing.
  Observer restoring;
  mutable Eigen::ArrayXd fn_scratch;  // drillcpp_obs_string_torque's normal force at a WOB
  mutable HandleError err;
  bool failed = false;  // a non-finite estimate: refuses updates until reset
};

struct drillcpp_opfit {
  OperatingPoints fit;
  mutable HandleError err;
  double last_t = 0;
  bool started = false;
};

struct drillcpp_sim {
  explicit drillcpp_sim(const CaseSpec& s) : sim(s) {}
  Simulator sim;
  mutable HandleError err;
  bool failed = false;  // a non-finite output: refuses steps until reset
};

struct drillcpp_rig {
  RigState rig;
  mutable HandleError err;
};

struct drillcpp_string {
  explicit drillcpp_string(const CaseSpec& s) : at(s) {}
  StringAtDepth at;
  mutable HandleError err;
};

namespace {

// Runs f(); maps exceptions to a status and stores the message (and an
// InputError's field) in `err`. std::string assignment may allocate, but only
// on the error path.
void keep_field(HandleError& err, const InputError& e) { err.field = e.field(); }
void keep_field(std::string&, const InputError&) {}
template <class E, class F>
int guarded(E* err, F&& f) {
  try {
    return f();
  } catch (const InputError& e) {
    if (err) *err = e.what();
    if (err) keep_field(*err, e);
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

template <class E>
int fail(E& err, int code, const std::string& msg) {
  err = msg;
  return code;
}

// A NULL handle: there is no handle to keep the message; *_errmsg(NULL) says so.
constexpr int kNullHandle = DRILLCPP_ERR_NULL;

// Copies the library's `have` values of a row into the caller's row of `cols`
// values; caller columns beyond the library's are set to NaN.
void put_row(const double* src, std::size_t have, double* dst, std::size_t cols) {
  const std::size_t k = std::min(have, cols);
  std::copy(src, src + k, dst);
  for (std::size_t j = k; j < cols; ++j) dst[j] = NAN;
}

// Values of a row that must be finite (the others may be NaN by definition):
// a case that passed validation but overflows is reported, never returned as numbers.
bool finite_cols(const double* row, std::initializer_list<int> cols) {
  for (int k : cols)
    if (!std::isfinite(row[k])) return false;
  return true;
}

// The batch rule of ERR_NUMERIC: rows from `i` on are NaN, the handle is failed.
int numeric_failure(HandleError& err, bool& failed, double t, double* out, std::size_t i, std::size_t n,
                    std::size_t cols) {
  for (std::size_t k = i * cols; k < n * cols; ++k) out[k] = NAN;
  failed = true;
  err = "the model produced non-finite values at t = " + fmt_num(t) +
        " s; the case is outside what the model can represent (check magnitudes and units); reset the handle";
  return DRILLCPP_ERR_NUMERIC;
}

int refuse_failed(HandleError& err) {
  err = "the handle failed earlier with non-finite values (DRILLCPP_ERR_NUMERIC); call *_reset first";
  return DRILLCPP_ERR_STATE;
}

// Entry i of one of the observer's logs (phase changes, events), which keep
// the last Observer::kLogSize entries. get(obs, -1, ...) returns the count;
// get(obs, k, t, c) writes entry k.
template <class Get>
int log_entry(const drillcpp_obs* o, const char* what, size_t i, double* time, int* code, Get get) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    if (!time || !code) return fail(o->err, DRILLCPP_ERR_NULL, std::string(what) + ": an output pointer is NULL");
    double t;
    int c;
    const size_t count = static_cast<size_t>(get(o->obs, -1, t, c));
    const size_t kept = std::min<size_t>(count, Observer::kLogSize);
    if (i < count - kept || i >= count)
      return fail(o->err, DRILLCPP_ERR_INVALID, std::string(what) + ": index " + std::to_string(i) +
                                                    " is not kept (count " + std::to_string(count) +
                                                    ", the last " + std::to_string(Observer::kLogSize) + " are kept)");
    get(o->obs, static_cast<std::int64_t>(i), *time, *code);
    return DRILLCPP_OK;
  });
}

// Builds a handle from the case; a failure leaves *out NULL and the message in the case.
template <class H, class... Args>
int create(drillcpp_case* c, H** out, const Args*... args) {
  if (out) *out = nullptr;  // on every failure *out is NULL
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    if (!out) return fail(c->err, DRILLCPP_ERR_NULL, "create: the output handle pointer is NULL");
    *out = new H(*args...);
    return DRILLCPP_OK;
  });
}

#define DRILLCPP_STR2(x) #x
#define DRILLCPP_STR(x) DRILLCPP_STR2(x)
constexpr const char* kVersionString =
    DRILLCPP_STR(DRILLCPP_VERSION_MAJOR) "." DRILLCPP_STR(DRILLCPP_VERSION_MINOR) "." DRILLCPP_STR(DRILLCPP_VERSION_PATCH);

}  // namespace

namespace {
// The load_* pattern: a handle is returned even on failure, holding the message.
template <class F>
int load_into(drillcpp_case** out, F&& load) {
  if (!out) return DRILLCPP_ERR_NULL;
  *out = nullptr;
  const int st = drillcpp_case_create(out);
  if (st != DRILLCPP_OK) return st;
  drillcpp_case* c = *out;
  return guarded(&c->err, [&] {
    CaseSpec spec;
    ObserverParams obs;
    load(spec, obs);
    c->spec = std::move(spec);
    c->obs = obs;
    return DRILLCPP_OK;
  });
}
}  // namespace

extern "C" {

int drillcpp_version_number(void) { return DRILLCPP_VERSION_NUMBER; }
const char* drillcpp_version_string(void) { return kVersionString; }
int drillcpp_abi_compatible(int major, int minor) {
  return major == DRILLCPP_ABI_MAJOR && minor >= 0 && minor <= DRILLCPP_ABI_MINOR;
}

const char* drillcpp_status_string(int status) {
  switch (status) {
    case DRILLCPP_OK: return "ok";
    case DRILLCPP_ERR_INVALID: return "invalid input";
    case DRILLCPP_ERR_NULL: return "null pointer";
    case DRILLCPP_ERR_STATE: return "invalid state";
    case DRILLCPP_ERR_NOMEM: return "out of memory";
    case DRILLCPP_ERR_INTERNAL: return "internal error";
    case DRILLCPP_ERR_NUMERIC: return "non-finite result";
    default: return "unknown status";
  }
}

int drillcpp_case_create(drillcpp_case** out) {
  if (!out) return DRILLCPP_ERR_NULL;
  *out = nullptr;
  return guarded(static_cast<std::string*>(nullptr), [&] {
    *out = new drillcpp_case();
    return DRILLCPP_OK;
  });
}

void drillcpp_case_destroy(drillcpp_case* c) { delete c; }

const char* drillcpp_case_errmsg(const drillcpp_case* c) { return c ? c->err.c_str() : "case handle is NULL"; }
const char* drillcpp_case_errfield(const drillcpp_case* c) { return c ? c->err.field.c_str() : ""; }
const char* drillcpp_sim_errfield(const drillcpp_sim* h) { return h ? h->err.field.c_str() : ""; }
const char* drillcpp_obs_errfield(const drillcpp_obs* h) { return h ? h->err.field.c_str() : ""; }
const char* drillcpp_opfit_errfield(const drillcpp_opfit* h) { return h ? h->err.field.c_str() : ""; }
const char* drillcpp_rig_errfield(const drillcpp_rig* h) { return h ? h->err.field.c_str() : ""; }
const char* drillcpp_string_errfield(const drillcpp_string* h) { return h ? h->err.field.c_str() : ""; }


int drillcpp_case_load_file(const char* path, drillcpp_case** out) {
  if (!path) {
    const int st = load_into(out, [](CaseSpec&, ObserverParams&) { throw InputError("case file: the path is NULL"); });
    return st == DRILLCPP_ERR_INVALID ? DRILLCPP_ERR_NULL : st;
  }
  return load_into(out, [&](CaseSpec& s, ObserverParams& o) { load_case_file(path, s, o); });
}

int drillcpp_case_load_string(const char* text, drillcpp_case** out) {
  if (!text) {
    const int st = load_into(out, [](CaseSpec&, ObserverParams&) { throw InputError("case text is NULL"); });
    return st == DRILLCPP_ERR_INVALID ? DRILLCPP_ERR_NULL : st;
  }
  return load_into(out, [&](CaseSpec& s, ObserverParams& o) { load_case(text, "<string>", "", s, o); });
}

int drillcpp_param_info(int id, const char** key, const char** unit, double* def, double* lo, double* hi) {
  const KeyRow* r = find_row(kCase, id);
  if (!r) return DRILLCPP_ERR_INVALID;
  if (key) *key = r->full;
  if (unit) *unit = si_unit(*r);
  if (def) *def = r->def * r->scale;
  if (lo) *lo = r->lo * r->scale;
  if (hi) *hi = r->hi * r->scale;
  return DRILLCPP_OK;
}

size_t drillcpp_key_count(void) { return key_count(); }

const char* drillcpp_key_text(size_t i, int what) {
  if (i >= key_count()) return nullptr;
  const KeyRow& r = key_row(i);
  switch (what) {
    case DRILLCPP_KEYTEXT_TABLE: return r.table;
    case DRILLCPP_KEYTEXT_KEY: return r.key;
    case DRILLCPP_KEYTEXT_UNIT: return r.unit;
    case DRILLCPP_KEYTEXT_DOC: return r.doc;
    case DRILLCPP_KEYTEXT_CHOICES: return (primary_of(r).flags & kEnum) ? primary_of(r).text : "";
    case DRILLCPP_KEYTEXT_HINT: return (primary_of(r).flags & kEnum) ? "" : primary_of(r).text;
    case DRILLCPP_KEYTEXT_PRIMARY: return r.is_alt() ? primary_of(r).key : "";
    case DRILLCPP_KEYTEXT_SI_UNIT: return si_unit(r);
    default: return nullptr;
  }
}

int drillcpp_key_value(size_t i, int what, double* v) {
  if (!v) return DRILLCPP_ERR_NULL;
  if (i >= key_count()) return DRILLCPP_ERR_INVALID;
  const KeyRow& r = key_row(i);
  const KeyRow& p = primary_of(r);
  switch (what) {
    case DRILLCPP_KEYVAL_DOMAIN: *v = r.domain; break;
    case DRILLCPP_KEYVAL_ID: *v = r.id; break;
    case DRILLCPP_KEYVAL_SCALE: *v = r.scale; break;
    case DRILLCPP_KEYVAL_DEFAULT: *v = r.def; break;
    case DRILLCPP_KEYVAL_MIN: *v = p.lo * p.scale / r.scale; break;
    case DRILLCPP_KEYVAL_MAX: *v = p.hi * p.scale / r.scale; break;
    case DRILLCPP_KEYVAL_FLAGS: *v = static_cast<double>(r.flags | (p.flags & ~static_cast<unsigned>(kAlt))); break;
    default: return DRILLCPP_ERR_INVALID;
  }
  return DRILLCPP_OK;
}

int drillcpp_case_add_section(drillcpp_case* c, const char* name, size_t* index) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    if (c->spec.sections.size() >= 100000) throw InputError("section: more than 100000 sections");
    SectionSpec s;  // the table's defaults
    s.name = name ? name : "";
    c->spec.sections.push_back(s);
    if (index) *index = c->spec.sections.size() - 1;
    return DRILLCPP_OK;
  });
}

int drillcpp_case_set_section(drillcpp_case* c, size_t i, int p, double v) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    if (i >= c->spec.sections.size())
      throw InputError("section index " + std::to_string(i) + " does not exist (the case has " +
                       std::to_string(c->spec.sections.size()) + " sections)");
    SectionSpec& s = c->spec.sections[i];
    const KeyRow* r = find_row(kSection, p);
    if (!r) throw InputError("unknown section parameter id " + std::to_string(p));
    check_si(*r, v, section_field(i, s) + "." + r->key, "section[" + std::to_string(i) + "]." + r->key);
    section_value(s, p) = v;
    return DRILLCPP_OK;
  });
}

int drillcpp_case_get_section(const drillcpp_case* c, size_t i, int p, double* v) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    if (!v) return fail(c->err, DRILLCPP_ERR_NULL, "get_section: value pointer is NULL");
    if (i >= c->spec.sections.size())
      return fail(c->err, DRILLCPP_ERR_INVALID, "section index " + std::to_string(i) + " does not exist");
    if (!find_row(kSection, p))
      return fail(c->err, DRILLCPP_ERR_INVALID, "unknown section parameter id " + std::to_string(p));
    *v = section_value(c->spec.sections[i], p);
    return DRILLCPP_OK;
  });
}

int drillcpp_case_section_count(const drillcpp_case* c, size_t* n) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    if (!n) return fail(c->err, DRILLCPP_ERR_NULL, "section_count: n is NULL");
    *n = c->spec.sections.size();
    return DRILLCPP_OK;
  });
}

int drillcpp_case_clear_sections(drillcpp_case* c) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    c->spec.sections.clear();
    return DRILLCPP_OK;
  });
}

int drillcpp_case_set_survey(drillcpp_case* c, size_t n, const double* md, const double* inc, const double* azi) {
  if (!c) return kNullHandle;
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

int drillcpp_case_set_survey_file(drillcpp_case* c, const char* path) {
  if (!c) return kNullHandle;
  if (!path) return fail(c->err, DRILLCPP_ERR_NULL, "survey file: the path is NULL");
  return guarded(&c->err, [&] {
    SurveyStations st = read_survey_csv(path, std::string("[survey] file ") + path);
    Survey check(st.md, st.inc, st.azi);  // validate now
    c->spec.survey_md = std::move(st.md);
    c->spec.survey_inc = std::move(st.inc);
    c->spec.survey_azi = std::move(st.azi);
    return DRILLCPP_OK;
  });
}

int drillcpp_case_get_survey(const drillcpp_case* c, size_t cap, double* md, double* inc, double* azi, size_t* n) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    if (!n) return fail(c->err, DRILLCPP_ERR_NULL, "get_survey: n is NULL");
    *n = c->spec.survey_md.size();
    if (!md && !inc && !azi) return DRILLCPP_OK;
    if (!md || !inc || !azi) return fail(c->err, DRILLCPP_ERR_NULL, "get_survey: give all three arrays or none");
    const size_t k = std::min(cap, *n);
    std::copy_n(c->spec.survey_md.begin(), k, md);
    std::copy_n(c->spec.survey_inc.begin(), k, inc);
    std::copy_n(c->spec.survey_azi.begin(), k, azi);
    return DRILLCPP_OK;
  });
}

int drillcpp_case_set_formations(drillcpp_case* c, size_t n, const double* top, const double* eps,
                                 const double* sigma) {
  if (!c) return kNullHandle;
  if (n > 0 && (!top || !eps || !sigma))
    return fail(c->err, DRILLCPP_ERR_NULL, "set_formations: top_md, eps and sigma must not be NULL");
  return guarded(&c->err, [&] {
    CaseSpec check;
    for (size_t i = 0; i < n; ++i) check.formations.push_back({top[i], eps[i], sigma[i]});
    check.validate_formations_values();  // the physical bit is checked at *_create
    c->spec.formations = std::move(check.formations);
    return DRILLCPP_OK;
  });
}

int drillcpp_case_get_formations(const drillcpp_case* c, size_t cap, double* top, double* eps, double* sigma,
                                 size_t* n) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    if (!n) return fail(c->err, DRILLCPP_ERR_NULL, "get_formations: n is NULL");
    *n = c->spec.formations.size();
    if (!top && !eps && !sigma) return DRILLCPP_OK;
    if (!top || !eps || !sigma) return fail(c->err, DRILLCPP_ERR_NULL, "get_formations: give all three arrays or none");
    const size_t k = std::min(cap, *n);
    for (size_t i = 0; i < k; ++i) {
      top[i] = c->spec.formations[i].top_md;
      eps[i] = c->spec.formations[i].specific_energy;
      sigma[i] = c->spec.formations[i].contact_stress;
    }
    return DRILLCPP_OK;
  });
}

int drillcpp_case_set(drillcpp_case* c, int p, double v) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    const KeyRow* r = find_row(kCase, p);
    if (!r) throw InputError("unknown case parameter id " + std::to_string(p));
    // NaN means "not set" for an optional real (bit_depth_m); never for a whole number
    if (!((r->flags & kOptional) && !(r->flags & kInt) && std::isnan(v))) check_si(*r, v, field_name(*r));
    set_param(c->spec, c->obs, p, v);
    return DRILLCPP_OK;
  });
}

int drillcpp_case_get(const drillcpp_case* c, int p, double* v) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    if (!v) return fail(c->err, DRILLCPP_ERR_NULL, "case_get: value pointer is NULL");
    if (!find_row(kCase, p)) return fail(c->err, DRILLCPP_ERR_INVALID, "unknown case parameter id " + std::to_string(p));
    *v = get_param(c->spec, c->obs, p);
    return DRILLCPP_OK;
  });
}

int drillcpp_case_set_schedule(drillcpp_case* c, int which, size_t n, const double* t, const double* v) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    const KeyRow* r = find_row(kSchedule, which);
    if (!r) throw InputError("unknown schedule id " + std::to_string(which));
    Schedule s(field_name(*r), t, v, n);
    check_si(*r, s.min_value(), field_name(*r));
    check_si(*r, s.max_value(), field_name(*r));
    *schedule_of(c->spec, which) = std::move(s);
    return DRILLCPP_OK;
  });
}

}  // extern "C"

namespace {
// Row `key` of the table with what messages call it: "[table] key" (as the
// loader) or "section[i] (name).key", and the field "table.key" or "section[i].key".
struct NamedKey {
  const KeyRow* row = nullptr;
  std::string where, field;
};
NamedKey named_key(const drillcpp_case* c, size_t key, size_t section) {
  if (key >= key_count()) throw InputError("unknown key index " + std::to_string(key) + " (drillcpp_key_count() = " +
                                           std::to_string(key_count()) + ")");
  NamedKey k;
  k.row = &key_row(key);
  if (std::strcmp(k.row->table, "section") == 0) {
    if (section >= c->spec.sections.size())
      throw InputError("section index " + std::to_string(section) + " does not exist (the case has " +
                       std::to_string(c->spec.sections.size()) + " sections)");
    k.where = section_field(section, c->spec.sections[section]) + "." + k.row->key;
    k.field = "section[" + std::to_string(section) + "]." + k.row->key;
  } else {
    k.where = "[" + std::string(k.row->table) + "] " + k.row->key;
    k.field = field_name(*k.row);
  }
  return k;
}
}  // namespace

extern "C" {

int drillcpp_case_set_key(drillcpp_case* c, size_t key, size_t section, size_t n, const double* t, const double* v) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    const NamedKey k = named_key(c, key, section);
    const KeyRow& p = primary_of(*k.row);
    if (!v || (p.flags & kSched && n > 1 && !t)) return fail(c->err, DRILLCPP_ERR_NULL, "set_key: an array is NULL");
    if (p.domain == kFile && std::strcmp(p.table, "survey") == 0 && p.flags & kList) {  // md, inclination, azimuth
      std::vector<double>* dst[3] = {&c->spec.survey_md, &c->spec.survey_inc, &c->spec.survey_azi};
      std::vector<double> x(n);
      for (size_t i = 0; i < n; ++i) x[i] = check_given(*k.row, v[i], k.where + "[" + std::to_string(i) + "]", k.field);
      *dst[p.id] = std::move(x);  // the stations are checked together at *_create
      return DRILLCPP_OK;
    }
    if (p.flags & (kList | kText) || p.domain == kFile)
      throw InputError(k.where + ": a list or text key (drillcpp_case_set_key_text, _set_formations)", k.field);
    if (p.flags & kSched) {
      if (n == 0) throw InputError(k.where + " must be a number or a non-empty list of [time_s, value] pairs", k.field);
      std::vector<double> tt(n), x(n);
      for (size_t i = 0; i < n; ++i) {
        tt[i] = n == 1 ? 0.0 : t[i];
        x[i] = check_given(*k.row, v[i], n == 1 ? k.where : k.where + "[" + std::to_string(i) + "]", k.field);
      }
      try {
        *schedule_of(c->spec, p.id) = Schedule(k.where, tt.data(), x.data(), n);
      } catch (const InputError& e) {
        throw InputError(e.what(), k.field);
      }
      return DRILLCPP_OK;
    }
    if (n != 1) throw InputError(k.where + " takes one value, got " + std::to_string(n), k.field);
    const double si = check_given(*k.row, v[0], k.where, k.field);
    if (p.domain == kSection) section_value(c->spec.sections[section], p.id) = si;
    else set_param(c->spec, c->obs, p.id, si);
    return DRILLCPP_OK;
  });
}

int drillcpp_case_validate(drillcpp_case* c) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    validate_case(c->spec, c->obs);
    return DRILLCPP_OK;
  });
}

int drillcpp_case_set_key_text(drillcpp_case* c, size_t key, size_t section, const char* text) {
  if (!c) return kNullHandle;
  return guarded(&c->err, [&] {
    if (!text) return fail(c->err, DRILLCPP_ERR_NULL, "set_key_text: the text is NULL");
    const NamedKey k = named_key(c, key, section);
    const KeyRow& p = primary_of(*k.row);
    if (p.flags & kEnum) {
      const int idx = enum_index(p, text);
      if (idx < 0) {
        std::string choices = p.text;
        std::replace(choices.begin(), choices.end(), '|', ',');
        throw InputError(k.where + " must be one of " + choices + " (a string in quotes), got '" + text + "'", k.field);
      }
      set_param(c->spec, c->obs, p.id, idx);
    } else if (std::strcmp(p.table, "section") == 0 && p.flags & kText) {  // [[section]] name
      c->spec.sections[section].name = text;
    } else if (p.flags & kText) {  // [survey] file
      const int st = drillcpp_case_set_survey_file(c, text);
      if (st != DRILLCPP_OK && c->err.field.empty()) c->err.field = k.field;
      return st;
    } else {
      throw InputError(k.where + " must be a number, got a string" + kUnitInValue, k.field);
    }
    return DRILLCPP_OK;
  });
}

size_t drillcpp_group_count(void) { return group_count(); }
const char* drillcpp_group_text(size_t i, int what) {
  if (i >= group_count()) return nullptr;
  const KeyGroup& g = group(i);
  switch (what) {
    case DRILLCPP_GROUPTEXT_TABLE: return g.table;
    case DRILLCPP_GROUPTEXT_FIRST: return g.first;
    case DRILLCPP_GROUPTEXT_SECOND: return g.second;
    case DRILLCPP_GROUPTEXT_RULE: return g.rule;
    default: return nullptr;
  }
}

size_t drillcpp_table_count(void) { return table_count(); }
const char* drillcpp_table_text(size_t i, int what) {
  return what == DRILLCPP_TABLETEXT_NAME ? table_name(i) : what == DRILLCPP_TABLETEXT_DOC ? table_doc(i) : nullptr;
}

int drillcpp_unit_info(const char* unit, const char** si, double* factor) {
  if (!unit) return DRILLCPP_ERR_NULL;
  const char* s = nullptr;
  double f = 0;
  if (!unit_info(unit, &s, &f)) return DRILLCPP_ERR_INVALID;
  if (si) *si = s;
  if (factor) *factor = f;
  return DRILLCPP_OK;
}

const char* drillcpp_column_text(const char* kind, size_t i, int what) {
  const ColumnRow* c = kind ? column_row(kind, i) : nullptr;
  if (!c) return nullptr;
  switch (what) {
    case DRILLCPP_COLTEXT_NAME: return c->name;
    case DRILLCPP_COLTEXT_UNIT: return c->unit;
    case DRILLCPP_COLTEXT_DOC: return c->doc;
    case DRILLCPP_COLTEXT_MACRO: return c->macro;
    default: return nullptr;
  }
}

int drillcpp_bit_params(double radius, double eps, double mu_gamma, double l, double sigma, double* a1, double* a2) {
  return drillcpp_bit_params_msg(radius, eps, mu_gamma, l, sigma, a1, a2, nullptr, 0);
}

int drillcpp_bit_params_msg(double radius, double eps, double mu_gamma, double l, double sigma, double* a1,
                            double* a2, char* msg, size_t msg_size) {
  if (msg && msg_size) msg[0] = '\0';
  std::string err;
  const int st = guarded(&err, [&] {
    if (!a1 || !a2) return fail(err, DRILLCPP_ERR_NULL, "bit_params: a1 or a2 is NULL");
    require_positive("bit.radius_m", radius);
    require_positive("bit.specific_energy_Pa", eps);
    require_nonnegative("bit.mu_gamma", mu_gamma);
    require_nonnegative("bit.wear_flat_m", l);
    require_nonnegative("bit.contact_stress_Pa", sigma);
    *a1 = bit_a1(radius, eps);
    *a2 = bit_a2(radius, mu_gamma, 1.0, l, sigma);
    return DRILLCPP_OK;
  });
  if (st != DRILLCPP_OK && msg && msg_size) {  // truncated to the caller's buffer, always terminated
    const size_t k = std::min(err.size(), msg_size - 1);
    std::memcpy(msg, err.data(), k);
    msg[k] = '\0';
  }
  return st;
}

int drillcpp_sim_create(drillcpp_case* c, drillcpp_sim** out) {
  if (out) *out = nullptr;
  if (!c) return kNullHandle;
  const int st = guarded(&c->err, [&] {
    c->spec.validate_for_simulator();
    return DRILLCPP_OK;
  });
  return st != DRILLCPP_OK ? st : create(c, out, &c->spec);
}

void drillcpp_sim_destroy(drillcpp_sim* s) { delete s; }

const char* drillcpp_sim_errmsg(const drillcpp_sim* s) { return s ? s->err.c_str() : "simulator handle is NULL"; }

const char* drillcpp_sim_warnings(const drillcpp_sim* s) { return s ? s->sim.grid().warnings.c_str() : ""; }

int drillcpp_sim_reset(drillcpp_sim* s) {
  if (!s) return kNullHandle;
  return guarded(&s->err, [&] {
    s->sim.reset();
    s->failed = false;
    return DRILLCPP_OK;
  });
}

int drillcpp_sim_step(drillcpp_sim* s, double* out, size_t out_cols) {
  return drillcpp_sim_run(s, 1, nullptr, 0, out, out_cols);
}

int drillcpp_sim_run(drillcpp_sim* s, size_t n, const double* in, size_t in_cols, double* out, size_t out_cols) {
  if (!s) return kNullHandle;
  return guarded(&s->err, [&] {
    if (n == 0) return DRILLCPP_OK;
    if (!out) return fail(s->err, DRILLCPP_ERR_NULL, "run: output array is NULL");
    if (out_cols == 0) return fail(s->err, DRILLCPP_ERR_INVALID, "run: out_cols must be >= 1 (pass DRILLCPP_SIM_COLUMNS)");
    if (in && in_cols == 0) return fail(s->err, DRILLCPP_ERR_INVALID, "run: in_cols must be >= 1 with an input array");
    if (n > SIZE_MAX / out_cols || (in && n > SIZE_MAX / in_cols))
      return fail(s->err, DRILLCPP_ERR_INVALID, "run: n rows overflow the address space");
    if (s->failed) return refuse_failed(s->err);
    const size_t used = std::min<size_t>(in_cols, DRILLCPP_SIM_INPUTS);
    if (in) {
      // The block velocity's bound is the ROP schedule's (params.def, drilling.rop_m_h).
      const KeyRow& rop = *find_row(kSchedule, DRILLCPP_S_ROP);
      const double rop_max = rop.hi * rop.scale;
      for (size_t i = 0; i < n; ++i)
        for (size_t col = 0; col < used; ++col) {
          const double v = in[i * in_cols + col];
          if (!std::isfinite(v) || (col == DRILLCPP_IN_WOB && v < 0) || (col == DRILLCPP_IN_ROP && std::abs(v) > rop_max)) {
            // Error path only: building the message may allocate.
            const std::string field =
                "inputs[" + std::to_string(i) + "]." + column_row("IN", col)->name;
            throw InputError("run: " + field + " = " + fmt_num(v) +
                                 (std::isfinite(v) ? (col == DRILLCPP_IN_ROP
                                                          ? " m/s is beyond " + fmt_num(rop_max) + " " + si_unit(rop) +
                                                                " (" + fmt_num(rop.hi) + " " + rop.unit + "): a unit mistake?"
                                                          : " N must be >= 0")
                                                   : " is not finite"),
                             field);
          }
        }
    }
    double row[kSimColumns];
    double inputs[kSimInputs];
    for (size_t i = 0; i < n; ++i) {
      if (in) {
        for (size_t col = 0; col < kSimInputs; ++col) inputs[col] = col < used ? in[i * in_cols + col] : NAN;
      }
      s->sim.step(in ? inputs : nullptr, row);
      put_row(row, kSimColumns, out + i * out_cols, out_cols);
      if (!finite_cols(row, {kColTime, kColOmegaTD, kColTauMotor, kColTauTop, kColOmegaBit, kColTauBit, kColRop,
                             kColBitDepth, kColBitAngle, kColWob, kColVBit, kColHookLoad}))
        return numeric_failure(s->err, s->failed, row[kColTime], out, i, n, out_cols);
    }
    return DRILLCPP_OK;
  });
}

int drillcpp_sim_nodes(const drillcpp_sim* s, size_t* n) {
  if (!s) return kNullHandle;
  return guarded(&s->err, [&] {
    if (!n) return fail(s->err, DRILLCPP_ERR_NULL, "nodes: n is NULL");
    *n = static_cast<size_t>(s->sim.grid().nodes);
    return DRILLCPP_OK;
  });
}

namespace {
// Profiles of a model (shared by the simulator and the observer handles).
int write_profile(HandleError& err, const Model& m, const Data& d, int which, double* out, size_t n) {
  if (!out) return fail(err, DRILLCPP_ERR_NULL, "profile: output array is NULL");
  if (n != static_cast<size_t>(m.grid.nodes))
    return fail(err, DRILLCPP_ERR_INVALID, "profile: n must equal the node count (*_nodes)");
  Eigen::Map<Eigen::ArrayXd> o(out, static_cast<Eigen::Index>(n));
  switch (which) {
    case DRILLCPP_PROF_X:
      for (const Section& s : m.sections)
        for (int j = 0; j <= s.cells; ++j) out[s.first_node + j] = s.x_top + j * s.dx;
      break;
    case DRILLCPP_PROF_OMEGA: d.solver.omega_profile(out); break;
    case DRILLCPP_PROF_TAU: d.solver.tau_profile(out); break;
    case DRILLCPP_PROF_NORMAL_FORCE: o = d.nf.force(); break;  // at the current WOB
    case DRILLCPP_PROF_TENSION: o = d.nf.tension(); break;
    case DRILLCPP_PROF_INCLINATION: o = m.nf.inclination(); break;
    case DRILLCPP_PROF_MD: o = m.nf.md(); break;
    default: return fail(err, DRILLCPP_ERR_INVALID, "profile: unknown profile id");
  }
  return DRILLCPP_OK;
}
}  // namespace

int drillcpp_sim_profile(const drillcpp_sim* s, int which, double* out, size_t n) {
  if (!s) return kNullHandle;
  return guarded(&s->err, [&] {
    return write_profile(s->err, s->sim.model(), s->sim.data(), which, out, n);
  });
}

int drillcpp_sim_info(const drillcpp_sim* s, int which, double* v) {
  if (!s) return kNullHandle;
  return guarded(&s->err, [&] {
    if (!v) return fail(s->err, DRILLCPP_ERR_NULL, "info: value pointer is NULL");
    const Grid& g = s->sim.grid();
    switch (which) {
      case DRILLCPP_INFO_DT: *v = g.dt; break;
      case DRILLCPP_INFO_STEPS_PER_SAMPLE: *v = static_cast<double>(g.steps_per_sample); break;
      case DRILLCPP_INFO_NODES: *v = g.nodes; break;
      case DRILLCPP_INFO_CELLS: *v = g.nodes - static_cast<double>(s->sim.sections().size()); break;
      case DRILLCPP_INFO_TRAVEL_TIME: *v = g.travel_time; break;
      case DRILLCPP_INFO_TIME: *v = s->sim.time(); break;
      case DRILLCPP_INFO_LENGTH: *v = g.length; break;
      case DRILLCPP_INFO_BREAKOFF_TORQUE: *v = s->sim.static_analysis().breakoff_torque; break;
      case DRILLCPP_INFO_SLIDING_TORQUE: *v = s->sim.static_analysis().sliding_torque; break;
      case DRILLCPP_INFO_TWIST: *v = s->sim.static_analysis().twist; break;
      case DRILLCPP_INFO_SECTIONS: *v = static_cast<double>(s->sim.sections().size()); break;
      case DRILLCPP_INFO_AXIAL_NODES: *v = s->sim.model().axial_grid.nodes; break;
      case DRILLCPP_INFO_AXIAL_TRAVEL_TIME: *v = s->sim.model().axial_grid.travel_time; break;
      case DRILLCPP_INFO_AXIAL_GRID_TIME:
        *v = (s->sim.model().axial_grid.nodes - static_cast<double>(s->sim.model().axial_sections.size())) * g.dt;
        break;
      case DRILLCPP_INFO_AXIAL_ENERGY: *v = s->sim.axial_energy(); break;
      case DRILLCPP_INFO_STATIC_HOOK_LOAD: *v = s->sim.model().static_hook_load; break;
      case DRILLCPP_INFO_FIRST_MODE: *v = first_mode_omega(s->sim.sections()); break;
      case DRILLCPP_INFO_TD_IMPEDANCE: *v = s->sim.top_drive().impedance(); break;
      default: return fail(s->err, DRILLCPP_ERR_INVALID, "info: unknown info id");
    }
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_create(drillcpp_case* c, drillcpp_obs** out) {
  return create(c, out, c ? &c->spec : nullptr, c ? &c->obs : nullptr);
}

void drillcpp_obs_destroy(drillcpp_obs* o) { delete o; }

const char* drillcpp_obs_errmsg(const drillcpp_obs* o) { return o ? o->err.c_str() : "observer handle is NULL"; }

const char* drillcpp_obs_warnings(const drillcpp_obs* o) { return o ? o->obs.model().grid.warnings.c_str() : ""; }

int drillcpp_obs_set_bit_depth(drillcpp_obs* o, double bit_depth) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    CaseSpec now = spec_at_depth(o->spec, bit_depth);  // a refused depth leaves the observer as it was
    Observer fresh(now, o->params);
    fresh.adopt(o->obs);
    Eigen::ArrayXd scratch = Eigen::ArrayXd::Zero(fresh.model().grid.nodes);
    Observer spare = fresh;
    o->restoring = std::move(spare);
    o->obs = std::move(fresh);
    o->fn_scratch = std::move(scratch);
    o->now = std::move(now);
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_reset(drillcpp_obs* o) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    o->obs.reset();
    o->failed = false;
    return DRILLCPP_OK;
  });
}

// n rows; `defer`: each update steps only the top and bit windows and leaves
// the rest of the string for drillcpp_obs_prepare (the single-sample call).
static int run_rows(drillcpp_obs* o, size_t n, const double* meas, size_t meas_cols, double* est, size_t est_cols,
                    bool defer) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    if (n == 0) return DRILLCPP_OK;
    if (!meas || !est) return fail(o->err, DRILLCPP_ERR_NULL, "observer run: an array is NULL");
    if (meas_cols < 3)
      return fail(o->err, DRILLCPP_ERR_INVALID,
                  "observer run: meas_cols = " + std::to_string(meas_cols) + " but a row needs at least t, speed, torque");
    if (est_cols == 0) return fail(o->err, DRILLCPP_ERR_INVALID, "observer run: est_cols must be >= 1");
    if (n > SIZE_MAX / meas_cols || n > SIZE_MAX / est_cols)
      return fail(o->err, DRILLCPP_ERR_INVALID, "observer run: n rows overflow the address space");
    if (o->failed) return refuse_failed(o->err);
    // Every time first, so a bad batch changes nothing. The checks allocate
    // nothing unless they fail (the message).
    {
      bool has_prev = o->obs.started();
      double prev = o->obs.last_time();
      for (size_t i = 0; i < n; ++i) {
        const double t = meas[i * meas_cols + DRILLCPP_MEAS_TIME];
        try {
          o->obs.check_time(t, has_prev, prev, i);
        } catch (const InputError& e) {  // the field of the refused row's time
          throw InputError(e.what(), "measurements[" + std::to_string(i) + "].t_s");
        }
        has_prev = true;
        prev = t;
      }
      double m[kMeasColumns], row[kEstColumns];
      for (size_t i = 0; i < n; ++i) {
        const double* src = meas + i * meas_cols;
        for (size_t k = 0; k < kMeasColumns; ++k) m[k] = k < meas_cols ? src[k] : NAN;
        o->obs.update(m, row, defer);
        put_row(row, kEstColumns, est + i * est_cols, est_cols);
        if (!finite_cols(row, {kEstTime, kEstOmegaTD, kEstOmegaBit, kEstTauBit, kEstBitAngle, kEstMuS, kEstMuK, kEstA1,
                               kEstA2, kEstError, kEstTauTop}))
          return numeric_failure(o->err, o->failed, row[kEstTime], est, i, n, est_cols);
      }
      return DRILLCPP_OK;
    }
  });
}

int drillcpp_obs_update(drillcpp_obs* o, const double* meas, size_t meas_cols, double* est, size_t est_cols) {
  return run_rows(o, 1, meas, meas_cols, est, est_cols, true);
}

int drillcpp_obs_run(drillcpp_obs* o, size_t n, const double* meas, size_t meas_cols, double* est, size_t est_cols) {
  return run_rows(o, n, meas, meas_cols, est, est_cols, false);
}

int drillcpp_obs_prepare(drillcpp_obs* o) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    o->obs.prepare();  // no allocation, nothing that throws
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_freeze(drillcpp_obs* o, int group, int frozen) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    if (group != DRILLCPP_GROUP_SIDE_FRICTION && group != DRILLCPP_GROUP_BIT)
      return fail(o->err, DRILLCPP_ERR_INVALID, "freeze: unknown parameter group");
    o->obs.freeze(group, frozen != 0);
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_nodes(const drillcpp_obs* o, size_t* n) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    if (!n) return fail(o->err, DRILLCPP_ERR_NULL, "nodes: n is NULL");
    *n = static_cast<size_t>(o->obs.model().grid.nodes);
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_profile(const drillcpp_obs* o, int which, double* out, size_t n) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    // The whole string first if the last update was deferred: its state, not
    // the observer's, changes representation (the handle was created non-const).
    const_cast<Observer&>(o->obs).prepare();
    return write_profile(o->err, o->obs.model(), o->obs.data(), which, out, n);
  });
}

int drillcpp_obs_set_state(drillcpp_obs* o, const double* omega, const double* tau, size_t n) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    if (!omega || !tau) return fail(o->err, DRILLCPP_ERR_NULL, "set_state: an array is NULL");
    const WaveSolver& w = o->obs.solver();
    if (n != static_cast<size_t>(w.nodes()))
      return fail(o->err, DRILLCPP_ERR_INVALID, "set_state: n must equal the node count (drillcpp_obs_nodes)");
    for (size_t k = 0; k < n; ++k)
      if (!std::isfinite(omega[k]) || !std::isfinite(tau[k]))
        return fail(o->err, DRILLCPP_ERR_INVALID, "set_state: omega and tau must be finite");
    Eigen::Map<const Eigen::ArrayXd> om(omega, n), ta(tau, n);
    o->obs.set_state(om, ta);
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_event_count(const drillcpp_obs* o, size_t* n) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    if (!n) return fail(o->err, DRILLCPP_ERR_NULL, "event_count: n is NULL");
    *n = static_cast<size_t>(o->obs.event_count());
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_event(const drillcpp_obs* o, size_t i, double* time, int* code) {
  return log_entry(o, "event", i, time, code, [](const Observer& obs, std::int64_t k, double& t, int& c) {
    if (k < 0) return obs.event_count();
    t = obs.event(k).time;
    c = obs.event(k).code;
    return k;
  });
}

const char* drillcpp_event_string(int code) { return flag_description(code); }

int drillcpp_obs_phase_count(const drillcpp_obs* o, size_t* n) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    if (!n) return fail(o->err, DRILLCPP_ERR_NULL, "phase_count: n is NULL");
    *n = static_cast<size_t>(o->obs.phase_changes());
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_phase_change(const drillcpp_obs* o, size_t i, double* time, int* phase) {
  return log_entry(o, "phase_change", i, time, phase, [](const Observer& obs, std::int64_t k, double& t, int& c) {
    if (k < 0) return obs.phase_changes();
    t = obs.phase_change(k).time;
    c = static_cast<int>(obs.phase_change(k).phase);
    return k;
  });
}

int drillcpp_obs_save(const drillcpp_obs* o, void* buf, size_t size, size_t* written) {
  if (!o) return kNullHandle;
  if (!written) return fail(o->err, DRILLCPP_ERR_NULL, "save: written is NULL");
  if (o->failed) return refuse_failed(o->err);
  return guarded(&o->err, [&] {
    Observer& obs = const_cast<Observer&>(o->obs);  // serialize() only reads when writing
    Archive measure(Archive::kMeasure, nullptr, 0);
    obs.serialize(measure);
    const size_t need = sizeof(CheckpointHeader) + measure.used();
    *written = need;
    if (!buf) return DRILLCPP_OK;  // the size query
    if (size < need)
      throw InputError("save: the buffer holds " + std::to_string(size) + " bytes, the checkpoint needs " +
                       std::to_string(need) + " (query the size with buf = NULL)");
    CheckpointHeader h;
    h.abi_major = DRILLCPP_ABI_MAJOR;
    h.abi_minor = DRILLCPP_ABI_MINOR;
    h.fingerprint = obs.fingerprint();
    h.payload = measure.used();
    auto* bytes = static_cast<unsigned char*>(buf);
    std::memcpy(bytes, &h, sizeof h);
    Archive out(Archive::kWrite, bytes + sizeof h, size - sizeof h);
    obs.serialize(out);
    h.checksum = checkpoint_checksum(bytes, need);
    std::memcpy(bytes, &h, sizeof h);
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_load(drillcpp_obs* o, const void* buf, size_t size) {
  if (!o) return kNullHandle;
  if (!buf) return fail(o->err, DRILLCPP_ERR_NULL, "load: buf is NULL");
  return guarded(&o->err, [&] {
    CheckpointHeader h, mine;
    if (size < sizeof h) throw InputError("load: " + std::to_string(size) + " bytes is not a drillcpp checkpoint");
    std::memcpy(&h, buf, sizeof h);
    if (std::memcmp(h.magic, mine.magic, sizeof h.magic) != 0) throw InputError("load: not a drillcpp checkpoint");
    if (h.format >= 1 && h.format <= 3)
      throw InputError("load: checkpoint format " + std::to_string(h.format) +
                       (h.format == 1   ? " (drillcpp 1.5 or older, no checksum)"
                        : h.format == 2 ? " (drillcpp 1.6.0 to 1.7.0, the observer's state in one list)"
                                        : " (drillcpp 1.7.1 to 1.9.0, operating points without formations)") +
                       "; this library reads format " + std::to_string(mine.format) +
                       " (the state piece by piece, operating points by formation): start the observer afresh (replay the log, or let it "
                       "re-converge) and save a new checkpoint");
    if (h.format != mine.format || h.double_size != mine.double_size || h.endian != mine.endian)
      throw InputError("load: checkpoint format " + std::to_string(h.format) +
                       " from another build or machine (this library reads format " + std::to_string(mine.format) + ")");
    if (h.abi_major != DRILLCPP_ABI_MAJOR || h.abi_minor != DRILLCPP_ABI_MINOR)
      throw InputError("load: checkpoint written by drillcpp ABI " + std::to_string(h.abi_major) + "." +
                       std::to_string(h.abi_minor) + ", this library is ABI " + std::to_string(DRILLCPP_ABI_MAJOR) +
                       "." + std::to_string(DRILLCPP_ABI_MINOR));
    if (h.fingerprint != o->obs.fingerprint())
      throw InputError("load: the checkpoint is of another case or other observer settings");
    if (h.payload != size - sizeof h)
      throw InputError("load: the checkpoint is " + std::to_string(size) + " bytes, its header says " +
                       std::to_string(h.payload + sizeof h) + " (truncated or padded)");
    const auto* bytes = static_cast<const unsigned char*>(buf);
    if (checkpoint_checksum(bytes, size) != h.checksum)
      throw InputError("load: the checkpoint's checksum does not match its bytes (corrupted in storage or transfer)");
    o->restoring = o->obs;  // a failure below leaves o->obs as it was
    Archive in(Archive::kRead, const_cast<unsigned char*>(bytes) + sizeof h, size - sizeof h);
    o->restoring.serialize(in);
    if (in.used() != h.payload)
      throw InputError("load: the checkpoint has " + std::to_string(h.payload - in.used()) +
                       " bytes after the state (corrupted)");
    o->obs = o->restoring;
    o->failed = false;
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_string_torque(const drillcpp_obs* o, double wob, double* per_mu) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    if (!per_mu) return fail(o->err, DRILLCPP_ERR_NULL, "string_torque: per_mu is NULL");
    const Model& m = o->obs.model();
    if (!std::isfinite(wob) || wob < 0 || wob > m.weight_in_mud)
      return fail(o->err, DRILLCPP_ERR_INVALID,
                  "string_torque: wob = " + fmt_num(wob) + " N must be in [0, " + fmt_num(m.weight_in_mud) +
                      "] (the string's weight in mud" + (wob > m.weight_in_mud && wob < 1e3 * m.weight_in_mud
                                                             ? "; kN or tonnes given as N?)" : ")"));
    m.nf.force_range(wob, 0, m.grid.nodes, o->fn_scratch.data());
    *per_mu = contact_torque(m.sections, o->fn_scratch).torque;
    return DRILLCPP_OK;
  });
}

int drillcpp_obs_info(const drillcpp_obs* o, int which, double* v) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    if (!v) return fail(o->err, DRILLCPP_ERR_NULL, "obs_info: value pointer is NULL");
    switch (which) {
      case DRILLCPP_OBS_INFO_STARTED: *v = o->obs.started() ? 1.0 : 0.0; break;
      case DRILLCPP_OBS_INFO_LAST_TIME: *v = o->obs.started() ? o->obs.last_time() : NAN; break;
      case DRILLCPP_OBS_INFO_DT: *v = o->obs.model().grid.dt; break;
      case DRILLCPP_OBS_INFO_BIT_DEPTH: *v = o->now.initial_bit_depth(); break;
      case DRILLCPP_OBS_INFO_STRING_LENGTH: *v = o->now.string_length(); break;
      default: return fail(o->err, DRILLCPP_ERR_INVALID, "obs_info: unknown info id " + std::to_string(which));
    }
    return DRILLCPP_OK;
  });
}


// ---- Operating points (ABI 1.7)

static_assert(DRILLCPP_OP_OK == static_cast<int>(OpStatus::Ok) && DRILLCPP_OP_NO_POINTS == static_cast<int>(OpStatus::NoPoints) &&
                  DRILLCPP_OP_ONE_LEVEL == static_cast<int>(OpStatus::OneLevel) &&
                  DRILLCPP_OP_NARROW_SPAN == static_cast<int>(OpStatus::NarrowSpan) &&
                  DRILLCPP_OP_UNPHYSICAL == static_cast<int>(OpStatus::Unphysical) &&
                  DRILLCPP_OP_STICK_SLIP == static_cast<int>(OpStatus::StickSlip),
              "operating-point status codes match the header");

int drillcpp_opfit_create(drillcpp_opfit** out) {
  if (!out) return DRILLCPP_ERR_NULL;
  *out = nullptr;
  std::string err;
  return guarded(&err, [&] {
    *out = new drillcpp_opfit();
    return DRILLCPP_OK;
  });
}

void drillcpp_opfit_destroy(drillcpp_opfit* f) { delete f; }

const char* drillcpp_opfit_errmsg(const drillcpp_opfit* f) { return f ? f->err.c_str() : "operating-point handle is NULL"; }

namespace {
double* op_param(OperatingPointParams& p, int id) {
  switch (id) {
    case DRILLCPP_OP_P_WINDOW: return &p.window_s;
    case DRILLCPP_OP_P_STEADY_REL: return &p.steady_rel;
    case DRILLCPP_OP_P_WOB_DRIFT_REL: return &p.wob_drift_rel;
    case DRILLCPP_OP_P_LEVEL_REL: return &p.level_rel;
    case DRILLCPP_OP_P_MIN_SPAN: return &p.min_span;
    case DRILLCPP_OP_P_DEPTH_SPAN: return &p.depth_span_m;
    case DRILLCPP_OP_P_BIT_RADIUS: return &p.bit_radius;
    case DRILLCPP_OP_P_CONFIDENCE: return &p.confidence;
    case DRILLCPP_OP_P_TORQUE_CV_MAX: return &p.torque_cv_max;
    case DRILLCPP_OP_P_CHANGE_REL: return &p.change_rel;
    default: return nullptr;
  }
}
}  // namespace

int drillcpp_opfit_set(drillcpp_opfit* f, int param, double value) {
  if (!f) return kNullHandle;
  return guarded(&f->err, [&] {
    OperatingPointParams p = f->fit.params();
    if (param == DRILLCPP_OP_P_MIN_LEVELS) {
      if (!(value >= 2 && value <= 64) || value != std::floor(value))
        throw InputError("operating_points.min_levels = " + fmt_num(value) + " must be a whole number in [2, 64]");
      p.min_levels = static_cast<int>(value);
    } else if (param == DRILLCPP_OP_P_CHANGE_POINTS) {
      if (!(value >= 1 && value <= 64) || value != std::floor(value))
        throw InputError("operating_points.change_points = " + fmt_num(value) + " must be a whole number in [1, 64]");
      p.change_points = static_cast<int>(value);
    } else if (double* slot = op_param(p, param)) {
      *slot = value;
    } else {
      throw InputError("opfit_set: unknown operating-point parameter id " + std::to_string(param) +
                       " (DRILLCPP_OP_P_*)");
    }
    f->fit = OperatingPoints(p);  // validates; a refused value leaves the fit as it was
    f->started = false;
    return DRILLCPP_OK;
  });
}

int drillcpp_opfit_get(const drillcpp_opfit* f, int param, double* value) {
  if (!f) return kNullHandle;
  return guarded(&f->err, [&] {
    if (!value) return fail(f->err, DRILLCPP_ERR_NULL, "opfit_get: value pointer is NULL");
    OperatingPointParams p = f->fit.params();
    if (param == DRILLCPP_OP_P_MIN_LEVELS) *value = p.min_levels;
    else if (param == DRILLCPP_OP_P_CHANGE_POINTS) *value = p.change_points;
    else if (double* slot = op_param(p, param)) *value = *slot;
    else return fail(f->err, DRILLCPP_ERR_INVALID, "opfit_get: unknown operating-point parameter id " + std::to_string(param));
    return DRILLCPP_OK;
  });
}

int drillcpp_opfit_run(drillcpp_opfit* f, size_t n, const double* rows, size_t cols) {
  if (!f) return kNullHandle;
  return guarded(&f->err, [&] {
    if (n == 0) return DRILLCPP_OK;
    if (!rows) return fail(f->err, DRILLCPP_ERR_NULL, "opfit_run: rows is NULL");
    if (cols < 4)
      return fail(f->err, DRILLCPP_ERR_INVALID,
                  "opfit_run: cols = " + std::to_string(cols) + " but a row needs at least time, ROP, speed, torque on bit");
    if (n > SIZE_MAX / cols) return fail(f->err, DRILLCPP_ERR_INVALID, "opfit_run: n rows overflow the address space");
    double prev = f->last_t;
    bool has_prev = f->started;
    for (size_t i = 0; i < n; ++i) {  // every time first: a bad batch changes nothing
      const double t = rows[i * cols + DRILLCPP_OP_IN_TIME];
      if (!std::isfinite(t) || (has_prev && !(t > prev)))
        return fail(f->err, DRILLCPP_ERR_INVALID,
                    "opfit_run: rows[" + std::to_string(i) + "].time = " + fmt_num(t) +
                        (std::isfinite(t) ? " s does not increase (previous " + fmt_num(prev) + " s): rows out of order?"
                                          : " is not finite"));
      prev = t, has_prev = true;
    }
    for (size_t i = 0; i < n; ++i) {
      const double* r = rows + i * cols;
      auto col = [&](int k) { return static_cast<size_t>(k) < cols ? r[k] : NAN; };
      const double ob = col(DRILLCPP_OP_IN_ON_BOTTOM);
      f->fit.update(r[DRILLCPP_OP_IN_TIME], r[DRILLCPP_OP_IN_ROP], r[DRILLCPP_OP_IN_OMEGA], r[DRILLCPP_OP_IN_TAU_BIT],
                    std::isnan(ob) ? true : ob > 0.5, col(DRILLCPP_OP_IN_DEPTH), col(DRILLCPP_OP_IN_WOB));
    }
    f->last_t = prev;
    f->started = true;
    return DRILLCPP_OK;
  });
}

namespace {
void put_fit(const OperatingFit& r, double* out, size_t cols) {
  const double row[DRILLCPP_OP_OUT_COLUMNS] = {static_cast<double>(r.status), static_cast<double>(r.points),
                                               static_cast<double>(r.levels), r.span, r.a1, r.a1_lo, r.a1_hi,
                                               r.a2, r.a2_lo, r.a2_hi, r.eps, r.eps_lo, r.eps_hi,
                                               static_cast<double>(r.formation), r.top, r.top_lo, r.top_hi};
  put_row(row, DRILLCPP_OP_OUT_COLUMNS, out, cols);
}
}  // namespace

namespace {
// The windows and formations of an OperatingPoints accumulator (a drillcpp_opfit's
// or the observer's split piece's), for the four pairs of calls below.
int op_count(HandleError& err, const char* what, size_t* n, size_t count) {
  if (!n) return fail(err, DRILLCPP_ERR_NULL, std::string(what) + ": n is NULL");
  *n = count;
  return DRILLCPP_OK;
}
int op_point(HandleError& err, const char* what, const OperatingPoints& ops, size_t i, double* out, size_t cols) {
  if (!out) return fail(err, DRILLCPP_ERR_NULL, std::string(what) + ": out is NULL");
  if (i >= static_cast<size_t>(ops.point_count()))
    return fail(err, DRILLCPP_ERR_INVALID, std::string(what) + ": index " + std::to_string(i) + " of " +
                                               std::to_string(ops.point_count()) + " points");
  const OperatingPoint& p = ops.point(static_cast<int>(i));
  const double row[DRILLCPP_OP_PT_COLUMNS] = {p.x, p.tau, p.depth, p.wob, p.t, p.d0, p.d1, p.dev, p.outlier ? 1.0 : 0.0};
  put_row(row, DRILLCPP_OP_PT_COLUMNS, out, cols);
  return DRILLCPP_OK;
}
int op_formation(HandleError& err, const char* what, const OperatingPoints& ops, size_t i, double* out, size_t cols) {
  if (!out) return fail(err, DRILLCPP_ERR_NULL, std::string(what) + ": out is NULL");
  if (i >= static_cast<size_t>(ops.formation_count()))
    return fail(err, DRILLCPP_ERR_INVALID, std::string(what) + ": index " + std::to_string(i) + " of " +
                                               std::to_string(ops.formation_count()) + " formations");
  put_fit(ops.formation_fit(static_cast<int>(i)), out, cols);
  return DRILLCPP_OK;
}
}  // namespace

int drillcpp_opfit_result(const drillcpp_opfit* f, double* out, size_t cols) {
  if (!f) return kNullHandle;
  return guarded(&f->err, [&] {
    if (!out) return fail(f->err, DRILLCPP_ERR_NULL, "opfit_result: out is NULL");
    put_fit(f->fit.fit(), out, cols);
    return DRILLCPP_OK;
  });
}

int drillcpp_opfit_formation_count(const drillcpp_opfit* f, size_t* n) {
  if (!f) return kNullHandle;
  return guarded(&f->err, [&] {
    return op_count(f->err, "opfit_formation_count", n, static_cast<size_t>(f->fit.formation_count()));
  });
}

int drillcpp_opfit_formation(const drillcpp_opfit* f, size_t i, double* out, size_t cols) {
  if (!f) return kNullHandle;
  return guarded(&f->err, [&] { return op_formation(f->err, "opfit_formation", f->fit, i, out, cols); });
}


int drillcpp_opfit_point_count(const drillcpp_opfit* f, size_t* n) {
  if (!f) return kNullHandle;
  return guarded(&f->err, [&] { return op_count(f->err, "opfit_point_count", n, static_cast<size_t>(f->fit.point_count())); });
}

int drillcpp_opfit_point(const drillcpp_opfit* f, size_t i, double* out, size_t cols) {
  if (!f) return kNullHandle;
  return guarded(&f->err, [&] { return op_point(f->err, "opfit_point", f->fit, i, out, cols); });
}

int drillcpp_obs_split_point_count(const drillcpp_obs* o, size_t* n) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    return op_count(o->err, "obs_split_point_count", n, static_cast<size_t>(o->obs.split().accumulator().point_count()));
  });
}

int drillcpp_obs_split_point(const drillcpp_obs* o, size_t i, double* out, size_t cols) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] { return op_point(o->err, "obs_split_point", o->obs.split().accumulator(), i, out, cols); });
}

int drillcpp_obs_split_formation_count(const drillcpp_obs* o, size_t* n) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    return op_count(o->err, "obs_split_formation_count", n,
                    static_cast<size_t>(o->obs.split().accumulator().formation_count()));
  });
}

int drillcpp_obs_split_formation(const drillcpp_obs* o, size_t i, double* out, size_t cols) {
  if (!o) return kNullHandle;
  return guarded(&o->err, [&] {
    return op_formation(o->err, "obs_split_formation", o->obs.split().accumulator(), i, out, cols);
  });
}

int drillcpp_opfit_reset(drillcpp_opfit* f) {
  if (!f) return kNullHandle;
  f->fit.reset();
  f->started = false;
  return DRILLCPP_OK;
}

const char* drillcpp_opfit_status_text(int status) {
  if (status < DRILLCPP_OP_OK || status > DRILLCPP_OP_STICK_SLIP) return nullptr;
  return op_status_text(static_cast<OpStatus>(status));
}

// ---- Rig state (ABI 1.7) ----
int drillcpp_rig_create(drillcpp_rig** out) {
  if (!out) return DRILLCPP_ERR_NULL;
  *out = nullptr;
  return guarded(static_cast<std::string*>(nullptr), [&] {
    *out = new drillcpp_rig();
    return DRILLCPP_OK;
  });
}

void drillcpp_rig_destroy(drillcpp_rig* r) { delete r; }

const char* drillcpp_rig_errmsg(const drillcpp_rig* r) { return r ? r->err.c_str() : "rig handle is NULL"; }

int drillcpp_rig_set(drillcpp_rig* r, int param, double value) {
  if (!r) return kNullHandle;
  return guarded(&r->err, [&] {
    r->rig.set(param, value);
    return DRILLCPP_OK;
  });
}

int drillcpp_rig_get(const drillcpp_rig* r, int param, double* value) {
  if (!r) return kNullHandle;
  return guarded(&r->err, [&] {
    if (!value) return fail(r->err, DRILLCPP_ERR_NULL, "rig_get: value pointer is NULL");
    *value = r->rig.get(param);
    return DRILLCPP_OK;
  });
}

int drillcpp_rig_param_info(int param, const char** key, const char** unit, double* default_value) {
  if (param < 0 || param >= kRigParams) return DRILLCPP_ERR_INVALID;
  const RigParamInfo& in = rig_param_info(param);
  if (key) *key = in.name;
  if (unit) *unit = in.unit;
  if (default_value) *default_value = in.def;
  return DRILLCPP_OK;
}

int drillcpp_rig_reset(drillcpp_rig* r) {
  if (!r) return kNullHandle;
  r->rig.reset();  // copies fixed-size arrays: no allocation, nothing that throws
  return DRILLCPP_OK;
}

int drillcpp_rig_run(drillcpp_rig* r, size_t n, const double* in, size_t in_cols, double* out, size_t out_cols) {
  if (!r) return kNullHandle;
  return guarded(&r->err, [&] {
    if (n == 0) return DRILLCPP_OK;
    if (!in || !out) return fail(r->err, DRILLCPP_ERR_NULL, "rig run: an array is NULL");
    if (in_cols < 1)
      return fail(r->err, DRILLCPP_ERR_INVALID, "rig run: in_cols = 0 but a row needs at least the time");
    if (out_cols == 0) return fail(r->err, DRILLCPP_ERR_INVALID, "rig run: out_cols must be >= 1");
    if (n > SIZE_MAX / in_cols || n > SIZE_MAX / out_cols)
      return fail(r->err, DRILLCPP_ERR_INVALID, "rig run: n rows overflow the address space");
    bool has_prev = r->rig.started();
    double prev = r->rig.last_time();
    for (size_t i = 0; i < n; ++i) {
      const double t = in[i * in_cols + DRILLCPP_RIG_IN_TIME];
      r->rig.check_time(t, has_prev, prev, i);
      if (std::isfinite(t)) {
        has_prev = true;
        prev = t;
      }
    }
    double row[kRigInputs], res[kRigOutputs];
    for (size_t i = 0; i < n; ++i) {
      const double* src = in + i * in_cols;
      for (size_t k = 0; k < static_cast<size_t>(kRigInputs); ++k) row[k] = k < in_cols ? src[k] : NAN;
      r->rig.update(row, res);
      put_row(res, kRigOutputs, out + i * out_cols, out_cols);
    }
    return DRILLCPP_OK;
  });
}

int drillcpp_rig_update(drillcpp_rig* r, const double* in, size_t in_cols, double* out, size_t out_cols) {
  return drillcpp_rig_run(r, 1, in, in_cols, out, out_cols);
}

const char* drillcpp_rig_state_string(int state) { return rig_state_name(state); }

int drillcpp_rig_state_wits(int state) { return rig_state_wits(state); }

}  // extern "C"

// ---- The string at a bit depth (cpp/string_at_depth.hpp) ----
static_assert(DRILLCPP_STR_COLUMNS == 6, "DRILLCPP_STR_* columns");

int drillcpp_string_create(drillcpp_case* c, drillcpp_string** out) {
  return create(c, out, c ? &c->spec : nullptr);
}

void drillcpp_string_destroy(drillcpp_string* s) { delete s; }

const char* drillcpp_string_errmsg(const drillcpp_string* s) { return s ? s->err.c_str() : "string handle is NULL"; }

int drillcpp_string_loads(const drillcpp_string* s, double bit_depth, double wob, double mu_axial, double* out,
                          size_t cols) {
  if (!s) return kNullHandle;
  return guarded(&s->err, [&] {
    if (!out && cols > 0) return fail(s->err, DRILLCPP_ERR_NULL, "string loads: out is NULL");
    const StringLoads l = s->at.at(bit_depth, wob, mu_axial);
    const double row[DRILLCPP_STR_COLUMNS] = {l.length,  l.torque_per_mu, l.drag_per_rad_s,
                                              l.hanging, l.pick_up,       l.slack_off};
    std::copy(row, row + std::min<size_t>(cols, DRILLCPP_STR_COLUMNS), out);
    for (size_t i = DRILLCPP_STR_COLUMNS; i < cols; ++i) out[i] = NAN;
    return DRILLCPP_OK;
  });
}

int drillcpp_string_info(const drillcpp_string* s, int which, double* v) {
  if (!s) return kNullHandle;
  return guarded(&s->err, [&] {
    if (!v) return fail(s->err, DRILLCPP_ERR_NULL, "string info: value pointer is NULL");
    switch (which) {
      case DRILLCPP_STR_INFO_CASE_BIT_DEPTH: *v = s->at.case_bit_depth(); break;
      case DRILLCPP_STR_INFO_MIN_BIT_DEPTH: *v = s->at.min_bit_depth(); break;
      default:
        return fail(s->err, DRILLCPP_ERR_INVALID,
                    "string info: which = " + std::to_string(which) + " is not a DRILLCPP_STR_INFO_* id");
    }
    return DRILLCPP_OK;
  });
}
