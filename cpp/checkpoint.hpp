// Checkpoints of a run's state (drillcpp_obs_save / drillcpp_obs_load): a
// versioned byte format. A header (magic, format version, library ABI, the
// fingerprint of the case, payload size) then the state, field by field,
// little-endian as the machine stores doubles (a checkpoint is for the same
// build family on the same machine architecture; the header refuses others).
// One `serialize(Archive&)` per class lists its state once: the same code
// measures, writes and reads, so the three cannot disagree.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "errors.hpp"

namespace drillcpp {

// FNV-1a over values, for the case fingerprint.
struct Fingerprint {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  void add(double v) {
    if (v == 0) v = 0;  // -0 and +0 alike
    add(&v, sizeof v);
  }
  void add(const Eigen::ArrayXd& a) {
    for (Eigen::Index i = 0; i < a.size(); ++i) add(a[i]);
  }
};

// Measures (buf null), writes or reads a state. Reading checks every length.
class Archive {
 public:
  enum Mode { kMeasure, kWrite, kRead };
  Archive(Mode m, unsigned char* buf, std::size_t size) : mode_(m), buf_(buf), size_(size) {}
  std::size_t used() const { return pos_; }
  bool reading() const { return mode_ == kRead; }

  // Scalars only: a struct's padding bytes would make equal states differ.
  template <class T>
  void io(T& v) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "io() takes scalars; list a struct's fields");
    bytes(&v, sizeof(T));
  }
  template <class T, std::size_t N>
  void io(T (&a)[N]) {
    for (T& x : a) io(x);
  }
  void io(std::vector<double>& v) { sized(v.data(), v.size()); }
  void io(Eigen::ArrayXd& a) { sized(a.data(), static_cast<std::size_t>(a.size())); }
  void io(Eigen::Map<Eigen::ArrayXd> a) { sized(a.data(), static_cast<std::size_t>(a.size())); }

 private:
  // A length, then the values; reading refuses another length (other case).
  void sized(double* p, std::size_t n) {
    std::uint64_t len = n;
    io(len);
    if (mode_ == kRead && len != n)
      throw InputError("checkpoint: an array of " + std::to_string(len) + " values where this observer has " +
                       std::to_string(n) + " (a checkpoint of another case)");
    bytes(p, n * sizeof(double));
  }
  void bytes(void* p, std::size_t n) {
    if (mode_ != kMeasure && pos_ + n > size_) throw InputError("checkpoint: the buffer is too short (truncated?)");
    if (mode_ == kWrite) std::memcpy(buf_ + pos_, p, n);
    if (mode_ == kRead) std::memcpy(p, buf_ + pos_, n);
    pos_ += n;
  }
  Mode mode_;
  unsigned char* buf_;
  std::size_t size_, pos_ = 0;
};

// The header every checkpoint starts with.
struct CheckpointHeader {  // 48 bytes, no padding
  char magic[8] = {'D', 'R', 'I', 'L', 'L', 'C', 'K', 'P'};
  std::uint32_t format = 1;                  // this layout
  std::uint32_t abi_major = 0, abi_minor = 0;  // the library that wrote it
  std::uint32_t double_size = sizeof(double), endian = 0x01020304, reserved = 0;  // no padding bytes
  std::uint64_t fingerprint = 0;             // of the case and observer settings
  std::uint64_t payload = 0;                 // bytes after the header
};

static_assert(sizeof(CheckpointHeader) == 48, "the checkpoint header has no padding");

}  // namespace drillcpp
