// The solver's hot loops over plain arrays (no Eigen, no state): the only
// code built for several instruction sets. With GCC on x86-64 each is
// compiled as target_clones for AVX-512, AVX2 and baseline x86-64 and picked
// at load time (DRILLCPP_NO_CLONES, the meson option clones=false, builds one
// version for the compiler's -march instead). Every version must give the
// same answer: tests/cpp/test_kernels.cpp builds this file for the x86-64
// baseline, -v2, -v3 and -v4 and compares each against a scalar reference
// (docs/TESTING.md "Every instruction set").
#pragma once

namespace drillcpp::kernels {

// Sum of C[k] over the nodes with |A[k] + B[k]| <= w2 (at rest), in a fixed
// order (the same result on every run and every instruction set).
double rest_contact(long n, const double* A, const double* B, const double* C, double w2);

// The checkerboard (two-cell) component of P at nodes [2, n - 2) into Q
// (Q[k] = -c/4 with c the alternating second difference, 0 where P does not
// zigzag); Q at other k is not written.
void checkerboard(long n, const double* P, double* Q);

// P[k] += g4 (Q[k - 1] + Q[k + 1] - 2 Q[k]) for k in [0, n); Q is read at
// [-1, n] (padded by the caller).
void uncheck(long n, double* P, const double* Q, double g4);

// Viscous damping ev and Coulomb friction (MODEL.md §4) at every node, added
// to A and B in place: at rest (|ev w| <= wc) held up to mu_s C, above it
// slowed by mu_k C but never reversed.
void source(long n, double* A, double* B, const double* C, double ev, double wc, double mu_s, double mu_k);

// The name of the version the dispatcher runs on this CPU ("avx512f",
// "avx2", "default", or "single" when built without clones), for tests and
// the benchmark's report.
const char* dispatched_level();

}  // namespace drillcpp::kernels
