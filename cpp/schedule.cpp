#include "schedule.hpp"

#include <algorithm>

namespace drillcpp {

Schedule::Schedule(const std::string& field, const double* t, const double* v, std::size_t n) {
  if (n == 0 || t == nullptr || v == nullptr)
    throw InputError(field + " needs at least one (time, value) point");
  t_.assign(t, t + n);
  v_.assign(v, v + n);
  for (std::size_t i = 0; i < n; ++i) {
    require_finite(field + " time[" + std::to_string(i) + "]", t_[i]);
    require_finite(field + " value[" + std::to_string(i) + "]", v_[i]);
    if (i > 0 && !(t_[i] > t_[i - 1]))
      throw InputError(field + " times must be strictly increasing (time[" + std::to_string(i) +
                       "] = " + fmt_num(t_[i]) + " after " + fmt_num(t_[i - 1]) + ")");
  }
}

double Schedule::min_value() const { return *std::min_element(v_.begin(), v_.end()); }
double Schedule::max_value() const { return *std::max_element(v_.begin(), v_.end()); }

double Schedule::at(double time, std::size_t& c) const {
  const std::size_t n = t_.size();
  if (n == 0) return 0.0;
  if (time <= t_[0]) { c = 0; return v_[0]; }
  if (time >= t_[n - 1]) { c = n - 1; return v_[n - 1]; }
  if (c >= n - 1 || t_[c] > time) c = 0;
  while (t_[c + 1] < time) ++c;
  const double w = (time - t_[c]) / (t_[c + 1] - t_[c]);
  return v_[c] + w * (v_[c + 1] - v_[c]);
}

}  // namespace drillcpp
