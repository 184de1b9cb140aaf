// libFuzzer harness over drillcpp_obs_load (checkpoint format 2): random and
// mutated checkpoints. The observer is the well_b case on a coarse grid, run
// for some samples with a spike and a dropout, then saved (the good
// checkpoint). The first input byte picks the mode:
//   0: the rest of the input is the checkpoint, as given;
//   1: the good checkpoint with the input's (offset, xor) pairs applied;
//   2: as 1, with the checksum recomputed over the result (an attacker's or a
//      buggy writer's checkpoint: only the range checks stand in the way).
// Contract: a documented status (OK or ERR_INVALID) with a message on
// refusal; a refusal leaves the observer exactly as it was (its next
// checkpoint is byte-identical to the good one); in mode 1 any change that
// alters a byte is refused (the checksum); a checkpoint of the good bytes
// loads and resumes exactly; an accepted one then runs samples with
// documented statuses. Replayed by `make test` (meson test
// fuzz_checkpoint_replay, tests/fuzz/corpus/checkpoint and
// tests/fuzz/crashes/checkpoint); `make fuzz` runs it with libFuzzer.
#include <drillcpp.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "checkpoint.hpp"
#include "fuzz_contract.hpp"

namespace {

constexpr const char* kHarness = "fuzz_checkpoint";

struct Fixture {
  drillcpp_case* c = nullptr;
  drillcpp_obs* o = nullptr;
  std::vector<double> meas;  // samples after the checkpoint
  std::vector<unsigned char> good;
  Fixture() {
    if (drillcpp_case_load_string(
            "[[section]]\nname = \"dp\"\nlength_m = 800\nod_m = 0.127\nid_m = 0.1086\n"
            "[[section]]\nname = \"dc\"\nlength_m = 100\nod_m = 0.171\nid_m = 0.0714\n"
            "[survey]\nmd_m = [0, 300, 1000]\ninclination_deg = [0, 0, 40]\nazimuth_deg = [0, 0, 0]\n"
            "[numerics]\ncells = 60\n",
            &c) != DRILLCPP_OK)
      fuzz::violation(kHarness, drillcpp_case_errmsg(c), -1, "fixture case");
    drillcpp_sim* s = nullptr;
    if (drillcpp_sim_create(c, &s) != DRILLCPP_OK || drillcpp_obs_create(c, &o) != DRILLCPP_OK)
      fuzz::violation(kHarness, "fixture handles", -1, drillcpp_case_errmsg(c));
    const int n = 400;
    std::vector<double> out(static_cast<std::size_t>(n) * DRILLCPP_SIM_COLUMNS);
    drillcpp_sim_run(s, n, nullptr, 0, out.data(), DRILLCPP_SIM_COLUMNS);
    drillcpp_sim_destroy(s);
    meas.assign(static_cast<std::size_t>(n) * DRILLCPP_MEAS_COLUMNS, NAN);
    for (int i = 0; i < n; ++i) {
      double* m = &meas[i * DRILLCPP_MEAS_COLUMNS];
      const double* r = &out[i * DRILLCPP_SIM_COLUMNS];
      m[DRILLCPP_MEAS_TIME] = r[DRILLCPP_COL_TIME];
      m[DRILLCPP_MEAS_OMEGA_TD] = (i > 150 && i < 160) ? NAN : r[DRILLCPP_COL_OMEGA_TD];
      m[DRILLCPP_MEAS_TORQUE] = i == 120 ? 1e9 : r[DRILLCPP_COL_TAU_MOTOR];
    }
    std::vector<double> est(static_cast<std::size_t>(n) * DRILLCPP_EST_COLUMNS);
    drillcpp_obs_run(o, 300, meas.data(), DRILLCPP_MEAS_COLUMNS, est.data(), DRILLCPP_EST_COLUMNS);
    meas.erase(meas.begin(), meas.begin() + 300 * DRILLCPP_MEAS_COLUMNS);
    good = save();
  }
  std::vector<unsigned char> save() const {
    size_t size = 0, written = 0;
    drillcpp_obs_save(o, nullptr, 0, &size);
    std::vector<unsigned char> b(size);
    if (drillcpp_obs_save(o, b.data(), b.size(), &written) != DRILLCPP_OK)
      fuzz::violation(kHarness, "save failed", -1, drillcpp_obs_errmsg(o));
    return b;
  }
};

void reseal(std::vector<unsigned char>& ck) {
  if (ck.size() < sizeof(drillcpp::CheckpointHeader)) return;
  drillcpp::CheckpointHeader h;
  std::memcpy(&h, ck.data(), sizeof h);
  h.checksum = drillcpp::checkpoint_checksum(ck.data(), ck.size());
  std::memcpy(ck.data(), &h, sizeof h);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Fixture fx;
  if (size == 0) return 0;
  const int mode = data[0] % 3;
  std::vector<unsigned char> ck;
  if (mode == 0) {
    ck.assign(data + 1, data + size);
  } else {
    ck = fx.good;
    for (size_t i = 1; i + 2 < size; i += 3) {  // (offset: 2 bytes, spread over the checkpoint; xor: 1 byte)
      const size_t at = ((static_cast<size_t>(data[i]) << 8 | data[i + 1]) * 2654435761u) % ck.size();
      ck[at] ^= data[i + 2];
    }
    if (mode == 2) reseal(ck);
  }
  const bool same = ck == fx.good;
  const int st = fuzz::check_status(kHarness, drillcpp_obs_load(fx.o, ck.data(), ck.size()), drillcpp_obs_errmsg(fx.o),
                                    "obs_load");
  if (st != DRILLCPP_OK) {
    if (st != DRILLCPP_ERR_INVALID && !(st == DRILLCPP_ERR_NULL && ck.empty()))  // an empty vector's data() may be NULL
      fuzz::violation(kHarness, "load refused with another status", st, "");
    if (same) fuzz::violation(kHarness, "the good checkpoint was refused", st, drillcpp_obs_errmsg(fx.o));
    if (fx.save() != fx.good) fuzz::violation(kHarness, "a refused load changed the observer", st, "");
    return 0;
  }
  if (mode == 1 && !same) fuzz::violation(kHarness, "a changed checkpoint was accepted (checksum)", st, "");
  if (same && fx.save() != fx.good) fuzz::violation(kHarness, "the good checkpoint did not resume exactly", st, "");
  std::vector<double> est(100 * DRILLCPP_EST_COLUMNS);
  const int rs = fuzz::check_status(kHarness,
                                    drillcpp_obs_run(fx.o, 100, fx.meas.data(), DRILLCPP_MEAS_COLUMNS, est.data(),
                                                     DRILLCPP_EST_COLUMNS),
                                    drillcpp_obs_errmsg(fx.o), "obs_run after load");
  (void)rs;
  // Back to the good state for the next input.
  if (drillcpp_obs_load(fx.o, fx.good.data(), fx.good.size()) != DRILLCPP_OK)
    fuzz::violation(kHarness, "reloading the good checkpoint failed", -1, drillcpp_obs_errmsg(fx.o));
  return 0;
}
