// The parameter table (cpp/params.def) as data: one row per case-file key,
// with its C id, unit, SI scale, default and bounds. The C setters and
// getters, the TOML loader, the bounds query and the reference docs all read
// these rows; range checks and their messages live here once.
#pragma once
#include <cstddef>
#include <string>

namespace drillcpp {

struct CaseSpec;
class Schedule;
struct ObserverParams;
struct SectionSpec;

enum KeyDomain { kCase = 0, kSection = 1, kSchedule = 2, kFile = 3 };
enum KeyFlags : unsigned {
  kReal = 0, kInt = 1, kEnum = 2, kText = 4, kSched = 8, kOpenLo = 16, kOptional = 32, kAlt = 64, kList = 128, kHintLo = 256, kBool = 512
};

struct KeyRow {
  KeyDomain domain;
  const char* name;  // header suffix
  int id;
  const char* table;
  const char* key;
  const char* unit;
  double scale;      // SI = key value * scale
  double def;        // default in the key's unit (NaN: required or not set)
  double lo, hi;     // range in the key's unit (of the primary row for kAlt rows)
  unsigned flags;
  const char* text;  // enum choices "a|b|c", or the likely mistake beyond hi
  const char* doc;
  const char* full;  // "table.key"
  bool is_alt() const { return flags & kAlt; }
};

std::size_t key_count();
const KeyRow& key_row(std::size_t i);
// The primary row of a (domain, id), or nullptr.
const KeyRow* find_row(KeyDomain d, int id);
// The row of a key in a TOML table ("section" for [[section]]), or nullptr.
const KeyRow* find_key(const std::string& table, const std::string& key);
// The primary (SI-bounded) row of any row (itself unless kAlt).
const KeyRow& primary_of(const KeyRow& r);
// "table.key" as messages name a case parameter.
std::string field_name(const KeyRow& r);
// The SI unit of a key's unit ("rpm" -> "rad/s", "ft" -> "m"; SI units unchanged).
const char* si_unit(const KeyRow& r);
// The known keys of a table, comma separated (for "unknown key" messages).
std::string known_keys(const std::string& table);

// Checks a value given in row r's unit (r may be a kAlt row) against the
// primary's range; throws InputError naming `where` (e.g. "friction.mu_static"),
// the value with its unit, the bound and the likely mistake, with `field`
// (default: where) as its field. Returns SI.
double check_key(const KeyRow& r, double value, const std::string& where, const std::string& field = "");
// A value given for row r by name (a file's key, drillcpp_case_set_key): 0 in
// an optional key that must be > 0 is refused ("leave the key out"), then check_key.
double check_given(const KeyRow& r, double value, const std::string& where, const std::string& field = "");
// The hint of a number given as a string ("5in").
extern const char* const kUnitInValue;
// Same for an SI value (the C setters): the message shows the key's unit.
void check_si(const KeyRow& r, double si, const std::string& where, const std::string& field = "");
// Index of `choice` among an enum row's choices, or -1.
int enum_index(const KeyRow& r, const std::string& choice);
// The choice name of an index ("" when out of range).
std::string enum_name(const KeyRow& r, int index);

// The keys that exclude each other (GROUP_ROW of params.def): FIRST against
// SECOND, space-separated keys; a key stands for all its spellings.
struct KeyGroup {
  const char* table;
  const char* first;
  const char* second;
  const char* rule;  // the loader's message after "[table] "
};
std::size_t group_count();
const KeyGroup& group(std::size_t i);
// The side (1 first, 2 second) of group g that row r (any spelling) is on, or 0.
int group_side(const KeyGroup& g, const KeyRow& r);
// Every spelling of side `side` (1, 2) of g, space separated, in the table's order.
std::string group_keys(const KeyGroup& g, int side);
// The tables of a case file (TABLE_ROW), in order, and one table's doc line.
std::size_t table_count();
const char* table_name(std::size_t i);
const char* table_doc(std::size_t i);
// The SI unit and factor of a unit of a key's name (UNIT_ROW); false if unknown.
bool unit_info(const char* unit, const char** si, double* factor);
// The columns of DRILLCPP_<KIND>_* (kind: "COL", "EST", "MEAS", "IN", "PROF"):
// column i's name (with its unit last), unit and doc, or nullptr beyond them.
struct ColumnRow {
  const char* kind;
  const char* macro;
  const char* name;
  const char* unit;
  const char* doc;
};
const ColumnRow* column_row(const char* kind, std::size_t i);
std::size_t column_count(const char* kind);

// Case parameters by id (SI): set without checks (a key of a group clears the
// keys of the group's other side: cells and cell_size_m, a1/a2 and the
// physical bit), and read.
void set_param(CaseSpec& s, ObserverParams& o, int id, double si);
double get_param(const CaseSpec& s, const ObserverParams& o, int id);
// The Schedule a DRILLCPP_S_* id names (nullptr for an unknown id).
Schedule* schedule_of(CaseSpec& s, int id);
// Section values by id (SI).
double& section_value(SectionSpec& s, int id);
double section_value(const SectionSpec& s, int id);

// Table defaults into a fresh case, observer settings and section.
// (either may be null).
void apply_defaults(CaseSpec* s, ObserverParams* o);
void apply_section_defaults(SectionSpec& s);
// Range checks of every table value (names in messages).
void check_case_params(const CaseSpec& s);
void check_observer_params(const ObserverParams& o);
void check_section_params(std::size_t i, const SectionSpec& s);

}  // namespace drillcpp
