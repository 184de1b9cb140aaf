#ifndef DRILLCPP_BENCH_C_REFERENCE_H
#define DRILLCPP_BENCH_C_REFERENCE_H
#ifdef __cplusplus
extern "C" {
#endif
/* Baseline ISA build. */
void cref_step(long n, const double* A, const double* B, const double* C, double* A2, double* B2, double ev,
               double wc, double mus, double muk);
/* Same loop with AVX-512 and AVX2 clones chosen at run time. */
void cref_step_dispatch(long n, const double* A, const double* B, const double* C, double* A2, double* B2,
                        double ev, double wc, double mus, double muk);
#ifdef __cplusplus
}
#endif
#endif
