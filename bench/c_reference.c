/* The hand-written C reference of the upwind update (same operations as
 * WaveSolver::source_and_transport): one fused loop the compiler vectorizes
 * (built with -O3 -fno-trapping-math, no -ffast-math). */
#include <math.h>

#include "c_reference.h"

void cref_step(int n, const double* restrict A, const double* restrict B, const double* restrict C,
               double* restrict A2, double* restrict B2, double ev, double wc, double mus, double muk) {
  int k;
  for (k = 0; k < n; ++k) {
    const double w = 0.5 * (A[k] + B[k]);
    const double ws = ev * w;
    const double aw = fabs(ws);
    const double cs = mus * C[k];
    const double km = muk * C[k];
    const double ck = km < aw ? km : aw;
    const double cap = aw <= wc ? cs : ck;
    const double lo = ws > -cap ? ws : -cap;
    const double cl = lo < cap ? lo : cap;
    const double d = ws - w - cl;
    /* node k feeds alpha at k+1 and beta at k-1. Buffers hold n+1 values so
     * the loop has no boundary branches: the new alpha is A2[0..n-1] and the
     * new beta is B2[1..n] (B2[k] holds node k-1). */
    A2[k + 1] = A[k] + d;
    B2[k] = B[k] + d;
  }
}
