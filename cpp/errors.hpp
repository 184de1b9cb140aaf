// Input validation errors. Thrown only during creation/configuration, caught
// at the C ABI boundary (capi.cpp) and turned into a status code plus a
// per-handle message. Never thrown from step functions.
#pragma once
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace drillcpp {

// `field` names the value the message is about, as "table.key" with the key
// as written ("drilling.wob_klbf"), "section[i].key" or "measurements[i].t_s";
// empty when the message is about no one value. It reaches C callers through
// drillcpp_*_errfield (ABI 1.8) and Python as DrillcppError.field.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& msg, std::string field = "")
      : std::runtime_error(msg), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

inline std::string fmt_num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// Checks that a value is finite and returns it; `field` names it in the message.
inline double require_finite(const std::string& field, double v) {
  if (!std::isfinite(v)) throw InputError(field + " must be a finite number, got " + fmt_num(v), field);
  return v;
}
inline double require_positive(const std::string& field, double v) {
  require_finite(field, v);
  if (!(v > 0)) throw InputError(field + " must be > 0, got " + fmt_num(v), field);
  return v;
}
inline double require_nonnegative(const std::string& field, double v) {
  require_finite(field, v);
  if (v < 0) throw InputError(field + " must be >= 0, got " + fmt_num(v), field);
  return v;
}

}  // namespace drillcpp
