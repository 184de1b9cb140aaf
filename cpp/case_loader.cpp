#include "case_loader.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#define TOML_HEADER_ONLY 1
#define TOML_ENABLE_FORMATTERS 0
// toml++ 3.3.0 asserts on some invalid texts ("[#]", "a=[}") instead of
// reporting them (marzer/tomlplusplus#301): its assertions off in every build,
// so those texts get its parse error. (Its __builtin_assume in clang release
// builds with NDEBUG remains; GCC, which the project builds with, has none.)
#define TOML_ASSERT(expr) static_assert(true)
#include <toml++/toml.h>

#include "../include/drillcpp.h"
#include "bit.hpp"
#include "case_spec.hpp"
#include "errors.hpp"
#include "observer_params.hpp"
#include "params.hpp"
#include "survey.hpp"
#include "survey_csv.hpp"

namespace drillcpp {

namespace {

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "a list";
    case toml::node_type::table: return "a table";
    case toml::node_type::integer:
    case toml::node_type::floating_point: return "a number";
    default: return "a date or time";
  }
}

// A table's entries in file order (toml++ keeps them sorted by key), so the
// first mistake reported is the first in the file.
std::vector<std::pair<std::string, const toml::node*>> in_file_order(const toml::table& t) {
  std::vector<std::pair<std::string, const toml::node*>> out;
  for (auto&& [k, v] : t) out.emplace_back(std::string(k.str()), &v);
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.second->source().begin.line < b.second->source().begin.line ||
           (a.second->source().begin.line == b.second->source().begin.line &&
            a.second->source().begin.column < b.second->source().begin.column);
  });
  return out;
}

class Loader {
 public:
  Loader(std::string source, std::string base_dir, CaseSpec& spec, ObserverParams& obs)
      : source_(std::move(source)), base_dir_(std::move(base_dir)), spec_(spec), obs_(obs) {}

  void load(const toml::table& root) {
    for (const auto& [key, np] : in_file_order(root)) {
      const toml::node& node = *np;
      bool known = false;
      for (std::size_t i = 0; i < table_count(); ++i) known |= key == table_name(i);
      if (!known) {
        std::string list;
        for (std::size_t i = 0; i < table_count(); ++i) list += (list.empty() ? "" : ", ") + std::string(table_name(i));
        fail(node, "unknown table or key '" + key + "' (known tables: " + list + ")");
      }
      if (key == "log") {  // the channel map of rig logs: read by the I/O layer (Python), not the core
        if (!node.is_table()) fail(node, "[log] must be a table (channel = {column = \"...\", unit = \"...\"})");
        continue;
      }
      if (key == "section") sections(node);
      else if (key == "survey") survey(node);
      else table(key, node);
    }
    if (spec_.sections.empty()) fail_at(1, "the case needs at least one section ([[section]] table)");
    if (!have_survey_) fail_at(1, "the case needs a [survey] table (md_m, inclination_deg, azimuth_deg, or file)");
    finish_bit();
  }

 private:
  // The field of a failure is the key being read (field_), "table.key" or
  // "section[i].key" with the key as written; empty between keys.
  [[noreturn]] void fail_at(long line, const std::string& msg) const {
    throw InputError(source_ + ":" + std::to_string(line) + ": " + msg, field_);
  }
  [[noreturn]] void fail(const toml::node& n, const std::string& msg) const {
    fail_at(static_cast<long>(n.source().begin.line), msg);
  }
  // A number (integer or float, not a boolean or a string) from a node.
  double number(const toml::node& n, const std::string& where) const {
    if (n.is_integer()) return static_cast<double>(n.as_integer()->get());
    if (n.is_floating_point()) return n.as_floating_point()->get();
    std::string hint;
    if (n.is_string()) hint = kUnitInValue;
    fail(n, where + " must be a number, got " + type_name(n) + hint);
  }
  // A value of row r (the key as typed) checked in its unit; returns SI.
  double value(const toml::node& n, const KeyRow& r, const std::string& where) const {
    try {
      return check_given(r, number(n, where), where, field_);
    } catch (const InputError& e) {
      if (std::string(e.what()).rfind(source_ + ":", 0) == 0) throw;
      fail(n, e.what());
    }
  }
  // Row of `key` in `table`, or an error listing the table's keys.
  const KeyRow& row(const std::string& table, const std::string& key, const toml::node& n) const {
    const KeyRow* r = find_key(table, key);
    if (!r) fail(n, "[" + table + "] has an unknown key '" + key + "' (known: " + known_keys(table) + ")");
    return *r;
  }
  // One spelling per value: a second key setting the same (domain, id) is
  // refused; and one side of each group (GROUP_ROW): a key whose group's other
  // side was given is refused with the group's rule.
  using Seen = std::map<std::pair<int, int>, std::string>;
  void claim(Seen& seen, const KeyRow& r, const std::string& table, const toml::node& n) const {
    auto [it, fresh] = seen.emplace(std::make_pair(static_cast<int>(r.domain), r.id), r.key);
    if (!fresh)
      fail(n, "[" + table + "] has both " + it->second + " and " + r.key + " for the same value: keep one");
    for (std::size_t i = 0; i < group_count(); ++i) {
      const KeyGroup& g = group(i);
      const int side = group_side(g, r);
      if (!side) continue;
      for (const auto& [id, key] : seen)
        if (const KeyRow* o = find_key(table, key); o && group_side(g, *o) == 3 - side)
          fail(n, "[" + table + "] " + g.rule);
    }
  }
  // "table.key" of a key being read (the key as written).
  void reading(const std::string& field) { field_ = field; }

  void sections(const toml::node& node) {
    if (node.is_array() && node.as_array()->empty()) fail(node, "the case needs at least one section ([[section]] table)");
    if (!node.is_array_of_tables()) fail(node, "section must be [[section]] tables (one per section, top to bottom)");
    for (const toml::node& item : *node.as_array()) {
      const toml::table& t = *item.as_table();
      SectionSpec s;
      const std::size_t i = spec_.sections.size();
      if (const toml::node* nm = t.get("name")) {
        if (!nm->is_string()) fail(*nm, "[[section]] " + std::to_string(i) + " name must be a string");
        s.name = nm->as_string()->get();
      }
      const std::string f = section_field(i, s);
      Seen seen;
      for (const auto& [key, vp] : in_file_order(t)) {
        const toml::node& v = *vp;
        reading("section[" + std::to_string(i) + "]." + key);
        if (key == "name") continue;
        const KeyRow& r = row("section", key, v);
        claim(seen, r, "section", v);
        section_value(s, r.id) = value(v, r, f + "." + key);
      }
      reading("");
      for (std::size_t k = 0; k < key_count(); ++k) {
        const KeyRow& r = key_row(k);
        if (r.domain == kSection && !r.is_alt() && std::isnan(r.def) && !seen.count({kSection, r.id}))
          fail(item, f + " needs " + r.key + alternatives(r));
      }
      spec_.sections.push_back(std::move(s));
    }
  }

  static std::string alternatives(const KeyRow& p) {
    std::string out;
    for (std::size_t k = 0; k < key_count(); ++k) {
      const KeyRow& r = key_row(k);
      if (r.is_alt() && r.domain == p.domain && r.id == p.id) out += std::string(" or ") + r.key;
    }
    return out;
  }

  void survey(const toml::node& node) {
    if (!node.is_table()) fail(node, "survey must be a [survey] table");
    const toml::table& t = *node.as_table();
    have_survey_ = true;
    if (const toml::node* file = t.get("file")) {
      reading("survey.file");
      if (t.size() > 1) {  // the file's group (GROUP_ROW) is stricter here: no other key at all
        for (std::size_t i = 0; i < group_count(); ++i)
          if (group_side(group(i), *find_key("survey", "file"))) fail(node, "[survey] " + std::string(group(i).rule));
      }
      if (!file->is_string() || file->as_string()->get().find_first_not_of(" \t") == std::string::npos)
        fail(*file, "[survey] file must be the path of a CSV file (a string in quotes), got " + type_name(*file));
      std::string p = file->as_string()->get();
      if (p[0] != '/' && !base_dir_.empty()) p = base_dir_ + "/" + p;
      try {
        SurveyStations st = read_survey_csv(p, "[survey] file " + file->as_string()->get());
        Survey check(st.md, st.inc, st.azi);
        spec_.survey_md = std::move(st.md);
        spec_.survey_inc = std::move(st.inc);
        spec_.survey_azi = std::move(st.azi);
      } catch (const InputError& e) {
        fail(*file, e.what());
      }
      return;
    }
    Seen seen;
    std::vector<double>* dst[3] = {&spec_.survey_md, &spec_.survey_inc, &spec_.survey_azi};
    for (const auto& [key, vp] : in_file_order(t)) {
      const toml::node& v = *vp;
      reading("survey." + key);
      const KeyRow& r = row("survey", key, v);
      claim(seen, r, "survey", v);
      if (!v.is_array()) fail(v, "[survey] " + key + " must be a list of numbers, got " + type_name(v));
      std::vector<double>& out = *dst[r.id];
      std::size_t j = 0;
      for (const toml::node& x : *v.as_array()) {
        const std::string where = "[survey] " + key + "[" + std::to_string(j++) + "]";
        if (!x.is_number()) fail(x, where + " must be a number, got " + type_name(x));
        out.push_back(value(x, r, where));
      }
    }
    reading("");
    for (int id = 0; id < 3; ++id)
      if (!seen.count({kFile, id})) fail(node, std::string("[survey] needs ") + find_row(kFile, id)->key +
                                                   alternatives(*find_row(kFile, id)) + " (or file = \"...\")");
    try {
      Survey check(spec_.survey_md, spec_.survey_inc, spec_.survey_azi);
    } catch (const InputError& e) {
      fail(node, e.what());
    }
  }

  void table(const std::string& name, const toml::node& node) {
    if (!node.is_table()) fail(node, "[" + name + "] must be a table, got " + type_name(node));
    Seen seen;
    for (const auto& [key, vp] : in_file_order(*node.as_table())) {
      const toml::node& v = *vp;
      reading(name + "." + key);
      const KeyRow& r = row(name, key, v);
      const KeyRow& p = primary_of(r);
      claim(seen, r, name, v);
      const std::string where = "[" + name + "] " + key;
      if (&p == find_key("bit", "formations")) {
        formations(v, where);
      } else if (p.flags & kEnum) {
        const int idx = v.is_string() ? enum_index(p, v.as_string()->get()) : -1;
        if (idx < 0) {
          std::string choices = p.text;
          for (char& c : choices)
            if (c == '|') c = ',';
          fail(v, where + " must be one of " + choices + " (a string in quotes), got " +
                      (v.is_string() ? "'" + v.as_string()->get() + "'" : type_name(v)));
        }
        set_param(spec_, obs_, p.id, idx);
      } else if (p.flags & kSched) {
        schedule(v, r, where);
      } else if (p.flags & kBool) {
        if (!v.is_boolean()) fail(v, where + " must be true or false, got " + (v.is_number() ? "a number" : type_name(v)));
        set_param(spec_, obs_, p.id, v.as_boolean()->get() ? 1.0 : 0.0);
      } else {
        if ((p.flags & kInt) && !v.is_integer() &&
            !(v.is_floating_point() && std::isfinite(v.as_floating_point()->get()) &&
              std::floor(v.as_floating_point()->get()) == v.as_floating_point()->get()))
          fail(v, where + " must be a whole number, got " + (v.is_number() ? fmt_num(*v.value<double>()) : type_name(v)));
        set_param(spec_, obs_, p.id, value(v, r, where));
        if (is_physical_bit(p.id)) bit_line_ = static_cast<long>(v.source().begin.line);
      }
    }
    reading("");
  }

  // [bit] formations = [[top_md_m, specific_energy_Pa, contact_stress_Pa], ...] (MODEL.md §8).
  void formations(const toml::node& v, const std::string& where) {
    if (!v.is_array())
      fail(v, where + " must be a list of [top_md_m, specific_energy_Pa, contact_stress_Pa] triples, got " +
                  type_name(v));
    spec_.formations.clear();
    std::size_t j = 0;
    for (const toml::node& layer : *v.as_array()) {
      const std::string w = where + "[" + std::to_string(j++) + "]";
      const toml::array* a = layer.as_array();
      if (!a || a->size() != 3 || !(*a)[0].is_number() || !(*a)[1].is_number() || !(*a)[2].is_number())
        fail(layer, w + " must be a [top_md_m, specific_energy_Pa, contact_stress_Pa] triple of numbers");
      spec_.formations.push_back({number((*a)[0], w), number((*a)[1], w), number((*a)[2], w)});
    }
    try {
      spec_.validate_formations_values();
    } catch (const InputError& e) {
      fail(v, e.what());
    }
  }

  // A number (held for all time) or [[time_s, value], ...].
  void schedule(const toml::node& v, const KeyRow& r, const std::string& where) {
    std::vector<double> t, x;
    if (v.is_number()) {
      t.push_back(0.0);
      x.push_back(value(v, r, where));
    } else if (v.is_array()) {
      std::size_t j = 0;
      for (const toml::node& pt : *v.as_array()) {
        const std::string w = where + "[" + std::to_string(j++) + "]";
        const toml::array* a = pt.as_array();
        if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
          fail(pt, w + " must be a [time_s, value] pair of numbers");
        t.push_back(number((*a)[0], w + " time"));
        x.push_back(value((*a)[1], r, w));
      }
      if (t.empty()) fail(v, where + " must be a number or a non-empty list of [time_s, value] pairs");
    } else {
      fail(v, where + " must be a number or a list of [time_s, value] pairs, got " + type_name(v));
    }
    try {
      *schedule_of(spec_, r.id) = Schedule(where, t.data(), x.data(), t.size());
    } catch (const InputError& e) {
      fail(v, e.what());
    }
  }

  // The physical bit data (radius, eps, mu_gamma, wear flat, sigma) give a1
  // and a2. The radius alone is a bit size (an observer's case: it estimates
  // a1, a2; a simulator refuses it, CaseSpec::validate_for_simulator).
  static bool is_physical_bit(int id) { return id >= DRILLCPP_P_BIT_RADIUS && id <= DRILLCPP_P_BIT_SIGMA; }
  void finish_bit() {
    const BitParams& b = spec_.bit;
    try {
      spec_.validate_physical_bit();
    } catch (const InputError& e) {
      field_ = e.field();
      fail_at(bit_line_, e.what());
    }
    if (!b.physical()) return;
    spec_.bit.a1 = bit_a1(b.radius, b.specific_energy);
    spec_.bit.a2 = bit_a2(b.radius, b.mu_gamma, 1.0, b.wear_flat, b.contact_stress);
  }

  std::string source_, base_dir_;
  CaseSpec& spec_;
  ObserverParams& obs_;
  bool have_survey_ = false;
  std::string field_;
  long bit_line_ = 1;
};

// toml++ 3.3.0 reaches __builtin_unreachable on some non-ASCII characters
// where it expects whitespace (#190, #295; fixed upstream by #305), e.g. a
// degree sign typed after a number. Case files are ASCII but for names and
// comments: anything else is refused here, with its line, before toml++ sees it.
// A quote opens a string only where TOML allows one (after = [ , { . or at the
// start of a key): after anything else toml++ is reading a bare value, and
// non-ASCII there reaches the bug too (found by the fuzzer: d=-nif'\uFEFE').
void check_ascii(const std::string& text, const std::string& source) {
  enum { kNormal, kComment, kBasic, kLiteral, kMultiBasic, kMultiLiteral } state = kNormal;
  long line = 1;
  char prev = '\n';  // the last character outside strings that is not a space or tab
  for (std::size_t i = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0; i < text.size(); ++i) {  // a BOM is fine
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const bool ascii = c < 0x80;
    if (c == '\n') ++line;
    switch (state) {
      case kNormal: {
        const bool opens = prev == '\n' || prev == '=' || prev == '[' || prev == ',' || prev == '{' || prev == '.';
        if (c != ' ' && c != '\t' && c != '\r') prev = static_cast<char>(c);
        if (c == '#') state = kComment;
        else if (c == '"' && opens) state = text.compare(i, 3, "\"\"\"") == 0 ? (i += 2, kMultiBasic) : kBasic;
        else if (c == '\'' && opens) state = text.compare(i, 3, "'''") == 0 ? (i += 2, kMultiLiteral) : kLiteral;
        else if (!ascii)
          throw InputError(source + ":" + std::to_string(line) +
                           ": a non-ASCII character outside a quoted string or a comment (units belong in the key "
                           "name: inclination_deg = 40, not 40\u00b0)");
        break;
      }
      case kComment:
        if (c == '\n') state = kNormal, prev = '\n';
        break;
      case kBasic:
        if (c == '\\' && i + 1 < text.size() && static_cast<unsigned char>(text[i + 1]) < 0x80) ++i;
        else if (c == '"' || c == '\n') state = kNormal, prev = c == '\n' ? '\n' : '"';
        else if (c == '\\') throw InputError(source + ":" + std::to_string(line) + ": a non-ASCII character after a backslash");
        break;
      case kLiteral:
        if (c == '\'' || c == '\n') state = kNormal, prev = c == '\n' ? '\n' : '\'';
        break;
      case kMultiBasic:
      case kMultiLiteral: {
        const char* end = state == kMultiBasic ? "\"\"\"" : "'''";
        if (state == kMultiBasic && c == '\\' && i + 1 < text.size() && text[i + 1] != '\n') ++i;
        else if (text.compare(i, 3, end) == 0) state = kNormal, i += 2, prev = '"';
        else if (!ascii)
          throw InputError(source + ":" + std::to_string(line) + ": a non-ASCII character in a multi-line string");
        break;
      }
    }
  }
}

}  // namespace

void load_case(const std::string& text, const std::string& source, const std::string& base_dir, CaseSpec& spec,
               ObserverParams& obs) {
  check_ascii(text, source);
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::string what(e.description());  // one line: toml++ quotes the offending character, newlines too
    for (std::size_t k; (k = what.find('\n')) != std::string::npos;) what.replace(k, 1, "\\n");
    throw InputError(source + ":" + std::to_string(e.source().begin.line) + ": the case file is not valid TOML: " + what);
  }
  Loader(source, base_dir, spec, obs).load(root);
  try {  // the relations between values: no one line holds them, the source is named
    validate_case(spec, obs);
  } catch (const InputError& e) {
    if (std::string(e.what()).rfind(source + ":", 0) == 0) throw;
    throw InputError(source + ": " + e.what(), e.field());
  }
}

void load_case_file(const std::string& path, CaseSpec& spec, ObserverParams& obs) {
  const std::string text = read_text_file(path, "case file", 16u << 20);
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  load_case(text, path, dir, spec, obs);
}

}  // namespace drillcpp
