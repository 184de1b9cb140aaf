// Checkpoints of a run's state (drillcpp_obs_save / drillcpp_obs_load): a
// versioned byte format. A header (magic, format version, library ABI, the
// fingerprint of the case, payload size, checksum) then the state, field by
// field, little-endian as the machine stores doubles (a checkpoint is for the
// same build family on the same machine architecture; the header refuses
// others). The checksum (FNV-1a, 64 bits, over the header with its checksum
// field zero and the payload) catches any changed byte: each step of FNV-1a
// is invertible, so two inputs that differ in one byte never hash alike.
// Reading also range-checks every bool, count and index, so a checkpoint
// whose checksum was recomputed over bad values is refused too.
// One `serialize(Archive&)` per class lists its state once: the same code
// measures, writes and reads, so the three cannot disagree. The observer's
// pieces (cpp/obs_*.hpp) each list their own, in the order of
// Observer::serialize; a piece's layout changing is a new format.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstddef>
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
  // A bool is one byte that must read 0 or 1 (any other is undefined as a bool).
  void io(bool& v) {
    unsigned char b = v ? 1 : 0;
    bytes(&b, 1);
    if (mode_ == kRead && b > 1) throw InputError("checkpoint: a flag reads " + std::to_string(b) + " (corrupted)");
    v = b == 1;
  }
  // A count or index read back must lie in [lo, hi]; `what` names it.
  template <class T>
  void io_in(T& v, T lo, T hi, const char* what) {
    io(v);
    if (mode_ == kRead && !(v >= lo && v <= hi))
      throw InputError(std::string("checkpoint: ") + what + " = " + std::to_string(v) + " outside [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "] (corrupted)");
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
struct CheckpointHeader {  // 56 bytes, no padding
  char magic[8] = {'D', 'R', 'I', 'L', 'L', 'C', 'K', 'P'};
  // This layout. 4: the observer's state piece by piece (docs/ABI.md
  // "Checkpoints"), its operating points by formation; 3 (drillcpp 1.7.1 to
  // 1.9.0): operating points without formations; 2 (drillcpp 1.6, 1.7.0):
  // the same header, the state in one list; 1 (drillcpp <= 1.5): no checksum.
  std::uint32_t format = 4;
  std::uint32_t abi_major = 0, abi_minor = 0;  // the library that wrote it
  std::uint32_t double_size = sizeof(double), endian = 0x01020304, reserved = 0;  // no padding bytes
  std::uint64_t fingerprint = 0;             // of the case and observer settings
  std::uint64_t payload = 0;                 // bytes after the header
  std::uint64_t checksum = 0;                // checkpoint_checksum of the whole checkpoint
};

static_assert(sizeof(CheckpointHeader) == 56, "the checkpoint header has no padding");

// FNV-1a over a whole checkpoint (header and payload, `size` bytes), its
// header's checksum field taken as zero.
inline std::uint64_t checkpoint_checksum(const unsigned char* buf, std::size_t size) {
  constexpr std::size_t at = offsetof(CheckpointHeader, checksum);
  Fingerprint f;
  f.add(buf, at);
  const std::uint64_t zero = 0;
  f.add(&zero, sizeof zero);
  f.add(buf + at + sizeof zero, size - at - sizeof zero);
  return f.h;
}

}  // namespace drillcpp
