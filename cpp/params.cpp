#include "params.hpp"

#include <cmath>
#include <cstring>
#include <type_traits>
#include <utility>

#include "../include/drillcpp.h"
#include "case_spec.hpp"
#include "errors.hpp"
#include "geometry.hpp"
#include "observer_params.hpp"

namespace drillcpp {

namespace {

constexpr KeyRow kRows[] = {
#define KEY_ROW(DOM, NAME, ID, TABLE, KEY, UNIT, SCALE, DEF, LO, HI, FLAGS, TEXT, DOC, MEMBER) \
  {DOM, #NAME, ID, TABLE, KEY, UNIT, SCALE, DEF, LO, HI, FLAGS, TEXT, DOC, TABLE "." KEY},
#include "params.def"
#undef KEY_ROW
};
constexpr std::size_t kRowCount = sizeof(kRows) / sizeof(kRows[0]);

constexpr KeyGroup kGroups[] = {
#define GROUP_ROW(TABLE, FIRST, SECOND, RULE) {TABLE, FIRST, SECOND, RULE},
#include "params.def"
#undef GROUP_ROW
};

struct TableRow {
  const char* name;
  const char* doc;
};
constexpr TableRow kTables[] = {
#define TABLE_ROW(NAME, DOC) {NAME, DOC},
#include "params.def"
#undef TABLE_ROW
};

struct UnitRow {
  const char* unit;
  const char* si;
  double factor;
};
constexpr UnitRow kUnits[] = {
#define UNIT_ROW(UNIT, SI_UNIT, FACTOR) {UNIT, SI_UNIT, FACTOR},
#include "params.def"
#undef UNIT_ROW
};

constexpr ColumnRow kColumns[] = {
#define COLUMN_ROW(KIND, MACRO, NAME, UNIT, DOC) {#KIND, #MACRO, NAME, UNIT, DOC},
#include "params.def"
#undef COLUMN_ROW
};
// Each column row is at its header macro's index within its kind, and every
// kind has as many rows as its count macro says.
constexpr bool same(const char* a, const char* b) { return *a == *b && (*a == 0 || same(a + 1, b + 1)); }
constexpr int column_index(const char* kind, const char* macro) {
  int n = 0;
  for (const ColumnRow& c : kColumns) {
    if (!same(c.kind, kind)) continue;
    if (same(c.macro, macro)) return n;
    ++n;
  }
  return -1;
}
constexpr int column_rows(const char* kind) {
  int n = 0;
  for (const ColumnRow& c : kColumns) n += same(c.kind, kind);
  return n;
}
#define COLUMN_ROW(KIND, MACRO, NAME, UNIT, DOC) \
  static_assert(column_index(#KIND, #MACRO) == DRILLCPP_##KIND##_##MACRO, "DRILLCPP_" #KIND "_" #MACRO " differs from params.def");
#include "params.def"
#undef COLUMN_ROW
static_assert(column_rows("COL") == DRILLCPP_SIM_COLUMNS && column_rows("EST") == DRILLCPP_EST_COLUMNS &&
                  column_rows("MEAS") == DRILLCPP_MEAS_COLUMNS && column_rows("IN") == DRILLCPP_SIM_INPUTS &&
                  column_rows("PROF") == DRILLCPP_PROF_MD + 1,
              "the COLUMN_ROWs of params.def differ from the header's column counts");

// The header's ids are the table's: one assertion per primary row.
#define KEY_ROW_kCase(NAME, ID) static_assert(DRILLCPP_P_##NAME == ID, "DRILLCPP_P_" #NAME " differs from params.def");
#define KEY_ROW_kSection(NAME, ID) static_assert(DRILLCPP_SEC_##NAME == ID, "DRILLCPP_SEC_" #NAME " differs from params.def");
#define KEY_ROW_kSchedule(NAME, ID) static_assert(DRILLCPP_S_##NAME == ID, "DRILLCPP_S_" #NAME " differs from params.def");
#define KEY_ROW_kFile(NAME, ID)
#define KEY_ROW(DOM, NAME, ID, TABLE, KEY, UNIT, SCALE, DEF, LO, HI, FLAGS, TEXT, DOC, MEMBER) KEY_ROW_##DOM(NAME, ID)
#include "params.def"
#undef KEY_ROW
#undef KEY_ROW_kCase
#undef KEY_ROW_kSection
#undef KEY_ROW_kSchedule
#undef KEY_ROW_kFile

constexpr int count_primary(KeyDomain d) {
  int n = 0;
  for (const KeyRow& r : kRows)
    if (r.domain == d && !(r.flags & kAlt)) ++n;
  return n;
}
static_assert(count_primary(kCase) == DRILLCPP_P_COUNT, "DRILLCPP_P_COUNT differs from the rows of params.def");
static_assert(count_primary(kSection) == DRILLCPP_SEC_COUNT, "DRILLCPP_SEC_COUNT differs from params.def");
// The flag bits and domains the header publishes are the table's.
static_assert(kInt == DRILLCPP_KEYFLAG_INT && kEnum == DRILLCPP_KEYFLAG_ENUM && kText == DRILLCPP_KEYFLAG_TEXT &&
                  kSched == DRILLCPP_KEYFLAG_SCHEDULE && kOpenLo == DRILLCPP_KEYFLAG_OPEN_MIN &&
                  kOptional == DRILLCPP_KEYFLAG_OPTIONAL && kAlt == DRILLCPP_KEYFLAG_ALT && kList == DRILLCPP_KEYFLAG_LIST &&
                  kHintLo == DRILLCPP_KEYFLAG_HINT_MIN && kBool == DRILLCPP_KEYFLAG_BOOL,
              "DRILLCPP_KEYFLAG_* differ from params.hpp");
static_assert(kCase == DRILLCPP_DOMAIN_CASE && kSection == DRILLCPP_DOMAIN_SECTION &&
                  kSchedule == DRILLCPP_DOMAIN_SCHEDULE && kFile == DRILLCPP_DOMAIN_FILE,
              "DRILLCPP_DOMAIN_* differ from params.hpp");

// Enum keys: the value is the index of the choice in TEXT, cast to the enum.
static_assert(static_cast<int>(NormalForceModel::WeightOnly) == 0 && static_cast<int>(NormalForceModel::SoftString) == 1,
              "friction.normal_force choices are weight-only|soft-string");
static_assert(static_cast<int>(TopDriveMode::PI) == 0 && static_cast<int>(TopDriveMode::Speed) == 1 &&
                  static_cast<int>(TopDriveMode::Torque) == 2 && static_cast<int>(TopDriveMode::Impedance) == 3 &&
                  static_cast<int>(TopDriveMode::SoftTorque) == 4,
              "top_drive.mode choices are pi|speed|torque|impedance|softtorque");
static_assert(static_cast<int>(ObsInput::MotorTorque) == 0 && static_cast<int>(ObsInput::SurfaceTorque) == 1,
              "observer.input choices are motor-torque|surface-torque");
static_assert(static_cast<int>(BitModel::Rate) == 0 && static_cast<int>(BitModel::DepthOfCut) == 1,
              "bit.model choices are rate|depth-of-cut");
static_assert(static_cast<int>(AxialTop::Velocity) == 0 && static_cast<int>(AxialTop::Autodriller) == 1,
              "axial.top choices are velocity|autodriller");
static_assert(static_cast<int>(ObsStart::Auto) == 0 && static_cast<int>(ObsStart::Rest) == 1 &&
                  static_cast<int>(ObsStart::Steady) == 2,
              "observer.start choices are auto|rest|steady");
static_assert(static_cast<int>(ObsSplit::Fit) == 0 && static_cast<int>(ObsSplit::Gradient) == 1,
              "observer.split choices are fit|gradient");

// A typed reference to where a parameter lives.
struct Ref {
  void* p = nullptr;
  void (*set)(void*, double) = nullptr;
  double (*get)(const void*) = nullptr;
};
template <class T>
Ref ref(T& x) {
  Ref r;
  r.p = &x;
  r.set = [](void* p, double v) {
    if constexpr (std::is_enum_v<T>) *static_cast<T*>(p) = static_cast<T>(static_cast<int>(v));
    else *static_cast<T*>(p) = static_cast<T>(v);
  };
  r.get = [](const void* p) {
    if constexpr (std::is_enum_v<T>) return static_cast<double>(static_cast<int>(*static_cast<const T*>(p)));
    else return static_cast<double>(*static_cast<const T*>(p));
  };
  return r;
}

// Where the value of a (domain, id) lives, from the MEMBER column of
// params.def, in one lookup: the structs given (non-null) are searched, the
// others' members expand to an empty Ref. A Schedule's Ref has no set/get.
Ref ref(Schedule& x) {
  Ref r;
  r.p = &x;
  return r;
}
Ref member_ref(KeyDomain domain, int id, CaseSpec* s, ObserverParams* o, BitParams* b, SectionSpec* sec) {
#define S(x) (s ? ref(s->x) : Ref{})
#define B(x) (b ? ref(b->x) : s ? ref(s->bit.x) : Ref{})
#define O(x) (o ? ref(o->x) : Ref{})
#define SEC(x) (sec ? ref(sec->x) : Ref{})
#define SCHED(x) (s ? ref(s->x) : Ref{})
#define NONE Ref{}
#define KEY_ROW(DOM, NAME, ID, TABLE, KEY, UNIT, SCALE, DEF, LO, HI, FLAGS, TEXT, DOC, MEMBER) \
  if (DOM == domain && !((FLAGS) & kAlt) && ID == id) return MEMBER;
#include "params.def"
#undef KEY_ROW
#undef S
#undef B
#undef O
#undef SEC
#undef SCHED
#undef NONE
  return Ref{};
}
Ref case_ref(CaseSpec* s, ObserverParams* o, int id) { return member_ref(kCase, id, s, o, nullptr, nullptr); }
Ref bit_ref(BitParams& b, int id) { return member_ref(kCase, id, nullptr, nullptr, &b, nullptr); }
Ref sec_ref(SectionSpec& sec, int id) { return member_ref(kSection, id, nullptr, nullptr, nullptr, &sec); }
Schedule* schedule_ref(CaseSpec& s, int id) {
  return static_cast<Schedule*>(member_ref(kSchedule, id, &s, nullptr, nullptr, nullptr).p);
}

std::string with_unit(double v, const char* unit) { return *unit ? fmt_num(v) + " " + unit : fmt_num(v); }

}  // namespace

std::size_t key_count() { return kRowCount; }
const KeyRow& key_row(std::size_t i) { return kRows[i]; }

const KeyRow* find_row(KeyDomain d, int id) {
  for (const KeyRow& r : kRows)
    if (r.domain == d && r.id == id && !r.is_alt()) return &r;
  return nullptr;
}

const KeyRow* find_key(const std::string& table, const std::string& key) {
  for (const KeyRow& r : kRows)
    if (table == r.table && key == r.key) return &r;
  return nullptr;
}

const KeyRow& primary_of(const KeyRow& r) {
  if (!r.is_alt()) return r;
  const KeyRow* p = find_row(r.domain, r.id);
  return p ? *p : r;
}

std::string field_name(const KeyRow& r) { return r.full; }

const char* si_unit(const KeyRow& r) {
  const char* si = r.unit;
  unit_info(r.unit, &si, nullptr);
  return si;
}

bool unit_info(const char* unit, const char** si, double* factor) {
  for (const UnitRow& u : kUnits)
    if (std::strcmp(unit, u.unit) == 0) {
      if (si) *si = u.si;
      if (factor) *factor = u.factor;
      return true;
    }
  return false;
}

std::size_t group_count() { return sizeof(kGroups) / sizeof(kGroups[0]); }
const KeyGroup& group(std::size_t i) { return kGroups[i]; }

namespace {
// Calls f(row) for each key named in a space-separated list of `table`.
template <class F>
void for_each_named(const char* table, const char* keys, F&& f) {
  for (const char* k = keys; *k;) {
    const char* end = std::strchr(k, ' ');
    const std::string key = end ? std::string(k, end) : std::string(k);
    if (const KeyRow* r = find_key(table, key)) f(primary_of(*r));
    k = end ? end + 1 : k + key.size();
  }
}
bool in_side(const KeyGroup& g, int side, const KeyRow& r) {
  if (std::strcmp(g.table, r.table) != 0) return false;
  bool found = false;
  for_each_named(g.table, side == 1 ? g.first : g.second,
                 [&](const KeyRow& p) { found |= p.domain == r.domain && p.id == r.id; });
  return found;
}
}  // namespace

int group_side(const KeyGroup& g, const KeyRow& r) { return in_side(g, 1, r) ? 1 : in_side(g, 2, r) ? 2 : 0; }

std::string group_keys(const KeyGroup& g, int side) {
  std::string out;
  for (const KeyRow& r : kRows)
    if (in_side(g, side, r)) out += (out.empty() ? "" : " ") + std::string(r.key);
  return out;
}

std::size_t table_count() { return sizeof(kTables) / sizeof(kTables[0]); }
const char* table_name(std::size_t i) { return i < table_count() ? kTables[i].name : nullptr; }
const char* table_doc(std::size_t i) { return i < table_count() ? kTables[i].doc : nullptr; }

const ColumnRow* column_row(const char* kind, std::size_t i) {
  for (const ColumnRow& c : kColumns)
    if (std::strcmp(c.kind, kind) == 0 && i-- == 0) return &c;
  return nullptr;
}
std::size_t column_count(const char* kind) {
  std::size_t n = 0;
  while (column_row(kind, n)) ++n;
  return n;
}

std::string known_keys(const std::string& table) {
  std::string out;
  for (const KeyRow& r : kRows)
    if (table == r.table) out += (out.empty() ? "" : ", ") + std::string(r.key);
  return out;
}

double check_key(const KeyRow& r, double v, const std::string& where, const std::string& field_arg) {
  const KeyRow& p = primary_of(r);
  const std::string& field = field_arg.empty() ? where : field_arg;
  const double si = v * r.scale;
  const double lo = p.lo * p.scale / r.scale, hi = p.hi * p.scale / r.scale;  // in r's unit
  const std::string shown = where + " = " + with_unit(v, r.unit);
  if (!std::isfinite(v)) throw InputError(where + " must be a finite number, got " + fmt_num(v), field);
  if ((p.flags & kOptional) && v == 0) return si;
  if ((p.flags & kBool) && v != 0 && v != 1) throw InputError(where + " must be true or false (1 or 0), got " + fmt_num(v), field);
  if ((p.flags & (kInt | kEnum)) && v != std::floor(v)) throw InputError(shown + " must be a whole number", field);
  if (p.flags & kEnum) {
    if (v < p.lo || v > p.hi)
      throw InputError(where + " must be one of " + std::string(p.text) + " (0.." + fmt_num(p.hi) + "), got " +
                       fmt_num(v), field);
    return si;
  }
  const bool open = p.flags & kOpenLo;
  if (open ? !(v > lo) : !(v >= lo))
    throw InputError(shown + " must be " + (open ? "> " : ">= ") + with_unit(lo, r.unit) +
                     ((p.flags & kHintLo) && !r.is_alt() ? std::string(": ") + p.text : ""), field);
  if (v > hi)
    throw InputError(shown + " is beyond " + with_unit(hi, r.unit) +
                     (*p.text && !r.is_alt() ? std::string(": ") + p.text : ""), field);
  return si;
}

double check_given(const KeyRow& r, double v, const std::string& where, const std::string& field) {
  // 0 stands for "not given" in an optional key's slot, so a 0 written in
  // the file would read as if the key were absent (cell_size_m = 0 then
  // blamed cells): refuse it for the keys that must be > 0 (cell size,
  // bit radius and specific energy, bit and hole depth). Elsewhere an
  // explicit 0 means what the key's doc says (mud_density 0: no mud).
  const KeyRow& p = primary_of(r);
  if ((p.flags & kOptional) && (p.flags & kOpenLo) && v == 0)
    throw InputError(where + " = 0 must be > " + fmt_num(p.lo * p.scale / r.scale) + " (leave the key out instead)",
                     field.empty() ? where : field);
  return check_key(r, v, where, field);
}

const char* const kUnitInValue =
    ": the unit is in the key's name; write the number alone (for example 5.0, not \"5in\")";

void check_si(const KeyRow& r, double si, const std::string& where, const std::string& field) {
  check_key(r, si / r.scale, where, field);
}

int enum_index(const KeyRow& r, const std::string& choice) {
  const char* s = r.text;
  for (int k = 0;; ++k) {
    const char* bar = std::strchr(s, '|');
    const std::size_t n = bar ? static_cast<std::size_t>(bar - s) : std::strlen(s);
    if (choice.size() == n && choice.compare(0, n, s, n) == 0) return k;
    if (!bar) return -1;
    s = bar + 1;
  }
}

std::string enum_name(const KeyRow& r, int index) {
  const char* s = r.text;
  for (int k = 0; k < index; ++k) {
    s = std::strchr(s, '|');
    if (!s) return "";
    ++s;
  }
  const char* bar = std::strchr(s, '|');
  return bar ? std::string(s, bar) : std::string(s);
}

namespace {
// The value of a key that is not given: "not set" (NaN, or 0 for an optional
// key whose default is a number: cells = 0 asks for cell_size_m), else its default.
double unset_value(const KeyRow& r) {
  return (r.flags & kOptional) ? (std::isnan(r.def) ? NAN : 0.0) : r.def * r.scale;
}
}  // namespace

void set_param(CaseSpec& s, ObserverParams& o, int id, double si) {
  const KeyRow* row = find_row(kCase, id);
  if (!row) return;
  // A key of a group clears the keys of the group's other side (GROUP_ROW).
  for (const KeyGroup& g : kGroups)
    if (const int side = group_side(g, *row))
      for_each_named(g.table, side == 1 ? g.second : g.first, [&](const KeyRow& other) {
        const Ref r = other.domain == kCase ? case_ref(&s, &o, other.id) : Ref{};
        if (r.p) r.set(r.p, unset_value(other));
      });
  const Ref r = case_ref(&s, &o, id);
  if (r.p) r.set(r.p, si);
}

Schedule* schedule_of(CaseSpec& s, int id) { return schedule_ref(s, id); }

double get_param(const CaseSpec& s, const ObserverParams& o, int id) {
  const Ref r = case_ref(const_cast<CaseSpec*>(&s), const_cast<ObserverParams*>(&o), id);
  return r.p ? r.get(r.p) : NAN;
}

double& section_value(SectionSpec& s, int id) { return *static_cast<double*>(sec_ref(s, id).p); }
double section_value(const SectionSpec& s, int id) {
  const Ref r = sec_ref(const_cast<SectionSpec&>(s), id);
  return r.get(r.p);
}

void apply_defaults(CaseSpec* s, ObserverParams* o) {
  for (const KeyRow& r : kRows) {
    if (r.is_alt()) continue;
    if (r.domain == kCase) {
      const Ref ref = case_ref(s, o, r.id);
      if (ref.p) ref.set(ref.p, r.def * r.scale);
    } else if (r.domain == kSchedule && s) {
      *schedule_ref(*s, r.id) = Schedule(r.def * r.scale);
    }
  }
}

ObserverParams::ObserverParams() { apply_defaults(nullptr, this); }

BitParams::BitParams(double a1_, double a2_, double omega_c_) : BitParams() {
  a1 = a1_;
  a2 = a2_;
  omega_c = omega_c_;
}

SectionSpec::SectionSpec() { apply_section_defaults(*this); }
SectionSpec::SectionSpec(std::string name_, double length_, double od_, double id_, double g, double rho,
                         double contact, double j, double a)
    : SectionSpec() {
  name = std::move(name_);
  length = length_, od = od_, id = id_, shear_modulus = g, density = rho;
  contact_radius = contact, polar_moment = j, area = a;
}

namespace {
BitParams bit_table_defaults() {
  BitParams b{BitParams::Blank{}};
  for (const KeyRow& r : kRows) {
    const Ref ref = r.domain == kCase && !r.is_alt() ? bit_ref(b, r.id) : Ref{};
    if (ref.p) ref.set(ref.p, r.def * r.scale);
  }
  return b;
}
}  // namespace

BitParams::BitParams() {
  static const BitParams defaults = bit_table_defaults();  // thread-safe, constant once built
  *this = defaults;
}

void apply_section_defaults(SectionSpec& s) {
  for (const KeyRow& r : kRows)
    if (r.domain == kSection && !r.is_alt()) sec_ref(s, r.id).set(sec_ref(s, r.id).p, r.def * r.scale);
}

namespace {
// Every primary row of the case domain whose value lives in s (observer = false) or o.
void check_rows(CaseSpec* s, ObserverParams* o) {
  for (const KeyRow& r : kRows) {
    if (r.domain != kCase || r.is_alt()) continue;
    const Ref ref = case_ref(s, o, r.id);
    if (!ref.p) continue;
    const double v = ref.get(ref.p);
    if ((r.flags & kOptional) && std::isnan(v)) continue;
    check_si(r, v, field_name(r));
  }
}
}  // namespace

void check_case_params(const CaseSpec& s) {
  check_rows(const_cast<CaseSpec*>(&s), nullptr);
  for (const KeyRow& r : kRows) {
    if (r.domain != kSchedule || r.is_alt()) continue;
    const Schedule& sch = *schedule_ref(const_cast<CaseSpec&>(s), r.id);
    if (sch.empty()) continue;
    check_si(r, sch.min_value(), field_name(r));
    check_si(r, sch.max_value(), field_name(r));
  }
}

void check_observer_params(const ObserverParams& o) { check_rows(nullptr, const_cast<ObserverParams*>(&o)); }

void check_section_params(std::size_t i, const SectionSpec& s) {
  const std::string f = section_field(i, s) + ".";
  for (const KeyRow& r : kRows) {
    if (r.domain != kSection || r.is_alt()) continue;
    const double v = section_value(s, r.id);
    const std::string field = "section[" + std::to_string(i) + "]." + r.key;
    if (std::isnan(v) && std::isnan(r.def)) throw InputError(f + r.key + " is required (not set)", field);
    check_si(r, v, f + r.key, field);
  }
}

}  // namespace drillcpp
