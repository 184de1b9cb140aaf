// Max, min and mean over the last `capacity` samples in O(1) amortised per
// sample, with all storage allocated up front (monotone deques in rings).
#pragma once
#include <cstdint>
#include <vector>

namespace drillcpp {

class SlidingWindow {
 public:
  SlidingWindow() = default;
  explicit SlidingWindow(int capacity)
      : cap_(capacity < 1 ? 1 : capacity), vals_(cap_), maxq_(cap_ + 1), minq_(cap_ + 1) {}
  void reset() { count_ = 0; sum_ = 0; maxh_ = maxt_ = minh_ = mint_ = 0; }
  void push(double v) {
    const std::int64_t i = count_++;
    if (i >= cap_) sum_ -= vals_[i % cap_];
    vals_[i % cap_] = v;
    sum_ += v;
    const std::int64_t oldest = count_ - cap_;
    push_q(maxq_, maxh_, maxt_, i, oldest, [&](std::int64_t j) { return vals_[j % cap_] <= v; });
    push_q(minq_, minh_, mint_, i, oldest, [&](std::int64_t j) { return vals_[j % cap_] >= v; });
  }
  int size() const { return static_cast<int>(count_ < cap_ ? count_ : cap_); }
  double max() const { return vals_[maxq_[maxh_ % qcap()] % cap_]; }
  double min() const { return vals_[minq_[minh_ % qcap()] % cap_]; }
  double mean() const { return sum_ / size(); }

 private:
  std::int64_t qcap() const { return cap_ + 1; }
  template <class Dominated>
  void push_q(std::vector<std::int64_t>& q, std::int64_t& head, std::int64_t& tail, std::int64_t i, std::int64_t oldest, Dominated dominated) {
    // Drop the samples the new one dominates, then those out of the window
    // (indices below `oldest`).
    while (tail > head && dominated(q[(tail - 1) % qcap()])) --tail;
    q[tail++ % qcap()] = i;
    while (q[head % qcap()] < oldest) ++head;
  }
  std::int64_t cap_ = 1;
  std::vector<double> vals_;
  std::vector<std::int64_t> maxq_, minq_;
  std::int64_t count_ = 0, maxh_ = 0, maxt_ = 0, minh_ = 0, mint_ = 0;
  double sum_ = 0;
};

}  // namespace drillcpp
