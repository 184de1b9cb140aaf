// Piecewise-linear schedule of (time, value) points, held constant before the
// first and after the last point. Evaluation allocates nothing; a cursor makes
// monotone-in-time evaluation O(1).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "errors.hpp"

namespace drillcpp {

class Schedule {
 public:
  Schedule() = default;
  explicit Schedule(double constant) : t_{0.0}, v_{constant} {}
  // Validates: at least one point, finite values, strictly increasing times.
  Schedule(const std::string& field, const double* t, const double* v, std::size_t n);

  bool empty() const { return t_.empty(); }
  std::size_t size() const { return t_.size(); }
  double min_value() const;
  double max_value() const;
  // Value at time `time`; `cursor` is caller-held state (start at 0).
  double at(double time, std::size_t& cursor) const;
  double at(double time) const {
    std::size_t c = 0;
    return at(time, c);
  }

 private:
  std::vector<double> t_, v_;
};

}  // namespace drillcpp
