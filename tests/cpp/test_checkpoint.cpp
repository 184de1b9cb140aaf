// Checkpoints under corruption (drillcpp_obs_load, format 2): a checkpoint
// resumes exactly or is refused with a message, never crashes and never
// resumes a changed state silently.
// 1. One bit flipped at every 7th byte (header and payload): every flip is
//    refused, and the refusals leave the observer as it was (its rows after
//    them are those of an observer that never saw them, bit for bit).
// 2. Every count, index, phase and flag the payload holds (found by a field
//    map: Observer::serialize run over an archive that records offsets) set
//    just outside its range, with the checksum recomputed as an attacker or a
//    buggy writer would: refused, with a message naming the field.
// 3. One bit flipped at every 7th byte with the checksum recomputed: accepted
//    or refused; if accepted, 50 more samples run with documented statuses.
// Run from the source root (it loads cases/well_b.toml).
#include <drillcpp.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "case_loader.hpp"
#include "case_spec.hpp"
#include "checkpoint.hpp"
#include "observer.hpp"
#include "observer_params.hpp"
#include "require.hpp"

using drillcpp::CheckpointHeader;

// The offsets of the payload's range-checked fields and flags.
struct FieldMap {
  struct Field {
    std::size_t at, size;
    std::string name;
    long double lo, hi;
    bool is_signed;
  };
  std::size_t pos = 0;
  std::vector<Field> fields;
  bool reading() const { return false; }
  template <class T>
  void io(T&) { pos += sizeof(T); }
  void io(bool&) { fields.push_back({pos, 1, "flag", 0, 1, false}), pos += 1; }
  template <class T, std::size_t N>
  void io(T (&a)[N]) { for (T& x : a) io(x); }
  void io(std::vector<double>& v) { pos += 8 + 8 * v.size(); }
  void io(Eigen::ArrayXd& a) { pos += 8 + 8 * static_cast<std::size_t>(a.size()); }
  void io(Eigen::Map<Eigen::ArrayXd> a) { pos += 8 + 8 * static_cast<std::size_t>(a.size()); }
  template <class T>
  void io_in(T&, T lo, T hi, const char* what) {
    fields.push_back({pos, sizeof(T), what, static_cast<long double>(lo), static_cast<long double>(hi),
                      std::is_signed_v<T>});
    pos += sizeof(T);
  }
};

static void reseal(std::vector<unsigned char>& ck) {
  CheckpointHeader h;
  std::memcpy(&h, ck.data(), sizeof h);
  h.checksum = drillcpp::checkpoint_checksum(ck.data(), ck.size());
  std::memcpy(ck.data(), &h, sizeof h);
}

// Writes v (an integer of `size` bytes, little-endian as the machine stores it) at p.
static void put(unsigned char* p, std::size_t size, long double v, bool is_signed) {
  if (size == 1) { const unsigned char b = static_cast<unsigned char>(v); std::memcpy(p, &b, 1); return; }
  if (size == 4) {
    if (is_signed) { const std::int32_t x = static_cast<std::int32_t>(v); std::memcpy(p, &x, 4); }
    else { const std::uint32_t x = static_cast<std::uint32_t>(v); std::memcpy(p, &x, 4); }
    return;
  }
  REQUIRE(size == 8);
  if (is_signed) { const std::int64_t x = static_cast<std::int64_t>(v); std::memcpy(p, &x, 8); }
  else { const std::uint64_t x = static_cast<std::uint64_t>(v); std::memcpy(p, &x, 8); }
}

static long double type_min(std::size_t size, bool is_signed) {
  if (!is_signed) return 0;
  return size == 4 ? std::numeric_limits<std::int32_t>::min() : std::numeric_limits<std::int64_t>::min();
}
static long double type_max(std::size_t size, bool is_signed) {
  if (size == 1) return 255;
  if (size == 4) return is_signed ? std::numeric_limits<std::int32_t>::max() : std::numeric_limits<std::uint32_t>::max();
  return is_signed ? static_cast<long double>(std::numeric_limits<std::int64_t>::max())
                   : static_cast<long double>(std::numeric_limits<std::uint64_t>::max());
}

int main() {
  const char* path = "cases/well_b.toml";
  drillcpp_case* c = nullptr;
  REQUIRE(drillcpp_case_load_file(path, &c) == DRILLCPP_OK);
  drillcpp_sim* s = nullptr;
  REQUIRE(drillcpp_sim_create(c, &s) == DRILLCPP_OK);
  const int n = 3000;
  std::vector<double> out(static_cast<std::size_t>(n) * DRILLCPP_SIM_COLUMNS);
  REQUIRE(drillcpp_sim_run(s, n, nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS) == DRILLCPP_OK);
  std::vector<double> meas(static_cast<std::size_t>(n) * DRILLCPP_MEAS_COLUMNS, NAN);
  for (int i = 0; i < n; ++i) {
    const double* r = &out[i * DRILLCPP_SIM_COLUMNS];
    double* m = &meas[i * DRILLCPP_MEAS_COLUMNS];
    m[DRILLCPP_MEAS_TIME] = r[DRILLCPP_COL_TIME];
    m[DRILLCPP_MEAS_OMEGA_TD] = r[DRILLCPP_COL_OMEGA_TD];
    m[DRILLCPP_MEAS_TORQUE] = (i % 97 == 5) ? 1e9 : r[DRILLCPP_COL_TAU_MOTOR];  // spikes: a counter in the state
  }
  drillcpp_obs *o = nullptr, *ref = nullptr;
  REQUIRE(drillcpp_obs_create(c, &o) == DRILLCPP_OK);
  REQUIRE(drillcpp_obs_create(c, &ref) == DRILLCPP_OK);
  std::vector<double> est(static_cast<std::size_t>(n) * DRILLCPP_EST_COLUMNS), est_ref(est.size());
  const int half = 2000;
  REQUIRE(drillcpp_obs_run(o, half, meas.data(), DRILLCPP_MEAS_COLUMNS, est.data(), DRILLCPP_EST_COLUMNS) == DRILLCPP_OK);
  REQUIRE(drillcpp_obs_run(ref, half, meas.data(), DRILLCPP_MEAS_COLUMNS, est_ref.data(), DRILLCPP_EST_COLUMNS) ==
          DRILLCPP_OK);
  size_t size = 0, written = 0;
  REQUIRE(drillcpp_obs_save(o, nullptr, 0, &size) == DRILLCPP_OK);
  std::vector<unsigned char> good(size);
  REQUIRE(drillcpp_obs_save(o, good.data(), good.size(), &written) == DRILLCPP_OK && written == size);
  REQUIRE(drillcpp_obs_load(o, good.data(), good.size()) == DRILLCPP_OK);  // the untouched one loads

  // 1. flips, checksum as written: all refused, the observer untouched.
  long flips = 0;
  for (std::size_t at = 0; at < good.size(); at += 7, ++flips) {
    std::vector<unsigned char> bad = good;
    bad[at] ^= static_cast<unsigned char>(1u << (at % 8));
    const int st = drillcpp_obs_load(o, bad.data(), bad.size());
    if (st != DRILLCPP_ERR_INVALID) {
      std::fprintf(stderr, "flip at byte %zu: status %d (%s)\n", at, st, drillcpp_obs_errmsg(o));
      REQUIRE(false);
    }
    REQUIRE(std::strlen(drillcpp_obs_errmsg(o)) > 0);
  }
  REQUIRE(drillcpp_obs_run(o, n - half, &meas[half * DRILLCPP_MEAS_COLUMNS], DRILLCPP_MEAS_COLUMNS,
                           &est[half * DRILLCPP_EST_COLUMNS], DRILLCPP_EST_COLUMNS) == DRILLCPP_OK);
  REQUIRE(drillcpp_obs_run(ref, n - half, &meas[half * DRILLCPP_MEAS_COLUMNS], DRILLCPP_MEAS_COLUMNS,
                           &est_ref[half * DRILLCPP_EST_COLUMNS], DRILLCPP_EST_COLUMNS) == DRILLCPP_OK);
  REQUIRE(std::memcmp(est.data(), est_ref.data(), est.size() * sizeof(double)) == 0);
  std::printf("%ld one-bit flips over %zu bytes: all refused, the observer unchanged\n", flips, good.size());

  // 2. each range-checked field just outside its range, resealed.
  drillcpp::CaseSpec spec;
  drillcpp::ObserverParams params;
  drillcpp::load_case_file(path, spec, params);
  drillcpp::Observer probe(spec, params);
  FieldMap map;
  probe.serialize(map);
  REQUIRE(map.pos + sizeof(CheckpointHeader) == good.size());  // the map lines up with the real layout
  int named = 0, flags = 0;
  for (const FieldMap::Field& f : map.fields) {
    for (long double v : {f.lo - 1, f.hi + 1}) {
      if (v < type_min(f.size, f.is_signed) || v > type_max(f.size, f.is_signed)) continue;
      std::vector<unsigned char> bad = good;
      put(bad.data() + sizeof(CheckpointHeader) + f.at, f.size, v, f.is_signed);
      reseal(bad);
      const int st = drillcpp_obs_load(o, bad.data(), bad.size());
      const std::string msg = drillcpp_obs_errmsg(o);
      if (st != DRILLCPP_ERR_INVALID || msg.find(f.name) == std::string::npos) {
        std::fprintf(stderr, "%s = %.0Lf: status %d, message '%s'\n", f.name.c_str(), v, st, msg.c_str());
        REQUIRE(false);
      }
      f.name == "flag" ? ++flags : ++named;
    }
  }
  REQUIRE(named >= 12 && flags >= 14);  // 14 bools, 9 scalars, 1 + 256 phases, two bounds each
  std::printf("%d counts and indices and %d flags out of range, resealed: each refused, naming it\n", named, flags);

  // 3. flips with the checksum recomputed: refused or accepted, never a crash.
  long accepted = 0, refused = 0;
  std::vector<double> tail(50 * DRILLCPP_EST_COLUMNS);
  for (std::size_t at = sizeof(CheckpointHeader); at < good.size(); at += 7) {
    std::vector<unsigned char> bad = good;
    bad[at] ^= static_cast<unsigned char>(1u << (at % 8));
    reseal(bad);
    const int st = drillcpp_obs_load(o, bad.data(), bad.size());
    if (st != DRILLCPP_OK) {
      REQUIRE(st == DRILLCPP_ERR_INVALID);
      ++refused;
      continue;
    }
    ++accepted;
    const int rs = drillcpp_obs_run(o, 50, &meas[half * DRILLCPP_MEAS_COLUMNS], DRILLCPP_MEAS_COLUMNS, tail.data(),
                                    DRILLCPP_EST_COLUMNS);
    REQUIRE(rs == DRILLCPP_OK || rs == DRILLCPP_ERR_NUMERIC || rs == DRILLCPP_ERR_INVALID);
    if (rs != DRILLCPP_OK) REQUIRE(drillcpp_obs_reset(o) == DRILLCPP_OK);
  }
  std::printf("resealed flips: %ld accepted (a state of other values, which then ran), %ld refused\n", accepted,
              refused);

  // A format-1 checkpoint (drillcpp 1.5 and older) is refused, saying so.
  std::vector<unsigned char> old = good;
  const std::uint32_t one = 1;
  std::memcpy(old.data() + offsetof(CheckpointHeader, format), &one, 4);
  REQUIRE(drillcpp_obs_load(o, old.data(), old.size()) == DRILLCPP_ERR_INVALID);
  REQUIRE(std::string(drillcpp_obs_errmsg(o)).find("format 1") != std::string::npos);

  drillcpp_obs_destroy(o);
  drillcpp_obs_destroy(ref);
  drillcpp_sim_destroy(s);
  drillcpp_case_destroy(c);
  return 0;
}
