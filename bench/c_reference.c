/* The hand-written C reference of the upwind update (same operations as
 * WaveSolver::source_and_transport): one fused loop the compiler vectorizes
 * (built with -O3 -fno-trapping-math, no -ffast-math). Two builds of the same
 * loop: baseline x86-64 flags, and with AVX-512 and AVX2 clones dispatched at run time,
 * as the library's kernel is. */
#include <math.h>

#include "c_reference.h"

#define CREF_BODY                                                       \
  long k;                                                               \
  for (k = 0; k < n; ++k) {                                             \
    const double w = 0.5 * (A[k] + B[k]);                               \
    const double ws = ev * w;                                           \
    const double aw = fabs(ws);                                         \
    const double cs = mus * C[k];                                       \
    const double km = muk * C[k];                                       \
    const double ck = km < aw ? km : aw;                                \
    const double cap = aw <= wc ? cs : ck;                              \
    const double lo = ws > -cap ? ws : -cap;                            \
    const double d = ws - w - (lo < cap ? lo : cap);                    \
    /* node k feeds alpha at k+1 and beta at k-1; buffers hold n+1 values \
     * so there are no boundary branches (B2[k] holds node k-1) */       \
    A2[k + 1] = A[k] + d;                                               \
    B2[k] = B[k] + d;                                                   \
  }

void cref_step(long n, const double* restrict A, const double* restrict B, const double* restrict C,
               double* restrict A2, double* restrict B2, double ev, double wc, double mus, double muk) {
  CREF_BODY
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void cref_step_dispatch(long n, const double* restrict A, const double* restrict B, const double* restrict C,
                        double* restrict A2, double* restrict B2, double ev, double wc, double mus, double muk) {
  CREF_BODY
}
