#include "kernels.hpp"

#include <cmath>

namespace drillcpp::kernels {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(DRILLCPP_NO_CLONES)
#define DRILLCPP_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#define DRILLCPP_HAVE_CLONES 1
#else
#define DRILLCPP_CLONES
#define DRILLCPP_HAVE_CLONES 0
#endif

// In kLanes partial sums the compiler keeps in vector registers (a single
// running sum would not vectorize without reassociating, which -ffast-math
// is not allowed to do here), then the tail in a sum of its own. Every C is
// loaded and multiplied by 1 or 0: GCC 12 at -O3 -mavx2 miscompiled the
// earlier form `cond ? C[k] : 0.0` (a masked load in the SLP-vectorized
// lanes lost about 4 % of the sum; docs/TESTING.md). A product cannot be
// turned back into a conditional load (C * 0 is -0 or NaN for some C), and
// the contact C is finite and >= 0 by construction.
DRILLCPP_CLONES
double rest_contact(long n, const double* __restrict A, const double* __restrict B, const double* __restrict C,
                    double w2) {
  constexpr long kLanes = 8;
  double part[kLanes] = {};
  long k = 0;
  for (; k + kLanes <= n; k += kLanes)
    for (long j = 0; j < kLanes; ++j) {
      const double held = std::abs(A[k + j] + B[k + j]) <= w2 ? 1.0 : 0.0;
      part[j] += held * C[k + j];
    }
  double tail = 0;
  for (; k < n; ++k) tail += (std::abs(A[k] + B[k]) <= w2 ? 1.0 : 0.0) * C[k];
  double sum = 0;
  for (double p : part) sum += p;
  return sum + tail;
}

DRILLCPP_CLONES
void checkerboard(long n, const double* __restrict P, double* __restrict Q) {
  for (long k = 2; k < n - 2; ++k) {
    const double cm = P[k - 2] + P[k] - 2.0 * P[k - 1];
    const double c0 = P[k - 1] + P[k + 1] - 2.0 * P[k];
    const double cp = P[k] + P[k + 2] - 2.0 * P[k + 1];
    const double nmax = cm > cp ? -cm : -cp;  // -max(cm, cp)
    const double nmin = cm < cp ? -cm : -cp;  // -min(cm, cp)
    const double lo = c0 < nmax ? c0 : nmax;  // min(c0, -cm, -cp)
    const double hi = c0 > nmin ? c0 : nmin;  // max(c0, -cm, -cp)
    Q[k] = -0.25 * ((lo > 0.0 ? lo : 0.0) + (hi < 0.0 ? hi : 0.0));
  }
}

// The flux form conserves the sum of P over each section (Q is 0 at the two
// nodes at each end).
DRILLCPP_CLONES
void uncheck(long n, double* __restrict P, const double* __restrict Q, double g4) {
  for (long k = 0; k < n; ++k) P[k] += g4 * (Q[k - 1] + Q[k + 1] - 2.0 * Q[k]);
}

// One fused loop the compiler vectorizes; -fno-trapping-math (not
// -ffast-math) keeps NaN semantics.
DRILLCPP_CLONES
void source(long n, double* __restrict A, double* __restrict B, const double* __restrict C, double ev, double wc,
            double mu_s, double mu_k) {
  for (long k = 0; k < n; ++k) {
    const double w = 0.5 * (A[k] + B[k]);
    const double ws = ev * w;
    const double aw = std::abs(ws);
    const double cs = mu_s * C[k];
    const double km = mu_k * C[k];
    const double ck = km < aw ? km : aw;
    const double cap = aw <= wc ? cs : ck;
    const double lo = ws > -cap ? ws : -cap;
    const double d = ws - w - (lo < cap ? lo : cap);
    A[k] += d;
    B[k] += d;
  }
}

const char* dispatched_level() {
#if DRILLCPP_HAVE_CLONES
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return "avx512f";
  if (__builtin_cpu_supports("avx2")) return "avx2";
  return "default";
#else
  return "single";
#endif
}

}  // namespace drillcpp::kernels
