// Every version of the solver's kernels (cpp/kernels.cpp) against a plain
// scalar reference, on random and edge inputs: lengths 0 to 64 and large,
// values exactly at the thresholds, NaN. meson builds this file once per
// instruction-set level, linked to cpp/kernels.cpp compiled for that level
// alone (-march=x86-64, -v2, -v3, -v4, without clones: KERNEL_LEVEL names
// it; the test skips, exit 77, where this CPU cannot run the level), and
// once against the library's clones (the dispatcher's pick on this CPU). So
// an AVX-512 test machine still runs the AVX2 and SSE code, and an AVX2 one
// the baseline. This file itself is built for the baseline without
// vectorization: the reference loops are plain scalar code.
//
// Tolerances: source, checkerboard and uncheck do the same operations per
// node in the same order in every version (-ffp-contract=off), so they must
// agree bit for bit (NaN with NaN). rest_contact sums in lanes, so only the
// order of additions may differ: |error| <= 2 n eps sum(C).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "kernels.hpp"

namespace k = drillcpp::kernels;

static int failures = 0;
#define CHECK(cond, ...)                                            \
  do {                                                              \
    if (!(cond)) {                                                  \
      ++failures;                                                   \
      if (failures <= 20) {                                         \
        std::fprintf(stderr, "%s:%d: %s: ", __FILE__, __LINE__, #cond); \
        std::fprintf(stderr, __VA_ARGS__);                          \
        std::fputc('\n', stderr);                                   \
      }                                                             \
    }                                                               \
  } while (0)

// ---- the scalar references (written from MODEL.md, not from the kernels)

static double ref_rest_contact(long n, const double* A, const double* B, const double* C, double w2) {
  double s = 0;
  for (long i = 0; i < n; ++i)
    if (std::fabs(A[i] + B[i]) <= w2) s += C[i];
  return s;
}

// Coulomb friction per node (MODEL.md §4): at rest (|ws| <= wc) static
// friction holds the node up to mu_s C; above, kinetic friction mu_k C slows
// it, but at most to a stop.
static void ref_source(long n, double* A, double* B, const double* C, double ev, double wc, double mu_s,
                       double mu_k) {
  for (long i = 0; i < n; ++i) {
    const double w = 0.5 * (A[i] + B[i]);
    const double ws = ev * w;
    double f;  // the friction's change of speed this step
    if (std::fabs(ws) <= wc) {
      const double cs = mu_s * C[i];
      f = ws > cs ? cs : ws < -cs ? -cs : ws;
    } else if (std::fabs(ws) > wc) {
      const double km = mu_k * C[i];
      const double c = km < std::fabs(ws) ? km : std::fabs(ws);
      f = ws > 0 ? c : -c;
    } else {
      f = std::numeric_limits<double>::quiet_NaN();  // NaN speed
    }
    const double d = ws - w - f;
    A[i] += d;
    B[i] += d;
  }
}

static void ref_checkerboard(long n, const double* P, double* Q) {
  for (long i = 2; i < n - 2; ++i) {
    const double cm = P[i - 2] + P[i] - 2.0 * P[i - 1];
    const double c0 = P[i - 1] + P[i + 1] - 2.0 * P[i];
    const double cp = P[i] + P[i + 2] - 2.0 * P[i + 1];
    double q = 0;
    // a zigzag: c0 of the opposite sign to both neighbours; its size is the smallest
    if (c0 > 0 && cm < 0 && cp < 0) q = std::fmin(c0, std::fmin(-cm, -cp));
    if (c0 < 0 && cm > 0 && cp > 0) q = std::fmax(c0, std::fmax(-cm, -cp));
    Q[i] = -0.25 * (q + 0.0);
  }
}

static void ref_uncheck(long n, double* P, const double* Q, double g4) {
  for (long i = 0; i < n; ++i) P[i] += g4 * (Q[i - 1] + Q[i + 1] - 2.0 * Q[i]);
}

// ---- comparison

static bool same(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return a == b;  // bit for bit up to the sign of zero
}

static std::mt19937_64 rng(20261220);
static double uni(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

// Values around the thresholds: wc and 2 wc exactly, just beside them, 0,
// and random speeds of both signs.
static double pick(double wc) {
  switch (rng() % 8) {
    case 0: return wc;
    case 1: return -wc;
    case 2: return std::nextafter(wc, 1e300);
    case 3: return std::nextafter(-wc, -1e300);
    case 4: return 0.0;
    default: return uni(-4 * wc, 4 * wc);
  }
}

static void test_rest_contact(long n) {
  const double wc = 0.75;  // w2 = 1.5: A = B = wc sums exactly to w2
  std::vector<double> A(n), B(n), C(n);
  double total = 0;
  for (long i = 0; i < n; ++i) {
    const double w = pick(wc);
    const double t = rng() % 3 == 0 ? 0.0 : uni(-3, 3);  // tau: A - B, which must not matter
    A[i] = w + t;
    B[i] = w - t;
    if (rng() % 5 == 0) { A[i] = wc; B[i] = wc; }  // exactly at the threshold: held
    C[i] = rng() % 7 == 0 ? 0.0 : uni(0, 1e4);
    total += C[i];
  }
  const double got = k::rest_contact(n, A.data(), B.data(), C.data(), 2 * wc);
  const double want = ref_rest_contact(n, A.data(), B.data(), C.data(), 2 * wc);
  const double tol = 2.0 * static_cast<double>(n + 1) * std::numeric_limits<double>::epsilon() * total;
  CHECK(std::fabs(got - want) <= tol, "rest_contact n=%ld: %.17g, reference %.17g", n, got, want);
  // Every node held, and none held: the whole sum and exactly 0.
  std::vector<double> Z(n, 0.0), F(n, 10.0);
  const double all = k::rest_contact(n, Z.data(), Z.data(), C.data(), 2 * wc);
  CHECK(std::fabs(all - total) <= tol, "rest_contact all held n=%ld: %.17g of %.17g", n, all, total);
  CHECK(k::rest_contact(n, F.data(), F.data(), C.data(), 2 * wc) == 0.0, "rest_contact none held n=%ld", n);
}

static void test_source(long n) {
  const double wc = 0.5, mu_s = 0.25, mu_k = 0.5;  // powers of two: thresholds hit exactly
  for (double ev : {1.0, 0.9990004998333750}) {
    std::vector<double> A(n), B(n), C(n);
    for (long i = 0; i < n; ++i) {
      const double w = pick(wc);
      const double t = uni(-2, 2);
      A[i] = w + t;
      B[i] = w - t;
      C[i] = uni(0, 3);
      switch (rng() % 6) {
        case 0: C[i] = std::fabs(ev * w) / mu_k; break;   // mu_k C == |ws|: friction just stops it
        case 1: C[i] = std::fabs(ev * w) / mu_s; break;   // mu_s C == |ws|: static just holds it
        case 2: C[i] = 0.0; break;
        default: break;
      }
    }
    if (n > 3) A[n / 2] = std::numeric_limits<double>::quiet_NaN();
    std::vector<double> A2 = A, B2 = B;
    k::source(n, A.data(), B.data(), C.data(), ev, wc, mu_s, mu_k);
    ref_source(n, A2.data(), B2.data(), C.data(), ev, wc, mu_s, mu_k);
    for (long i = 0; i < n; ++i) {
      CHECK(same(A[i], A2[i]), "source n=%ld ev=%g node %ld: alpha %.17g, reference %.17g", n, ev, i, A[i], A2[i]);
      CHECK(same(B[i], B2[i]), "source n=%ld ev=%g node %ld: beta %.17g, reference %.17g", n, ev, i, B[i], B2[i]);
    }
  }
}

static void test_checkerboard_uncheck(long n) {
  // P: smooth, monotone, kinked and zigzag stretches; Q padded by one each side.
  std::vector<double> P(n), Q(n + 2, 7.0), Q2(n + 2, 7.0);
  for (long i = 0; i < n; ++i) {
    switch ((i / 9) % 4) {
      case 0: P[i] = 0.1 * i; break;
      case 1: P[i] = (i % 2 ? 1.0 : -1.0) * uni(0.5, 1.5); break;
      case 2: P[i] = std::fabs(static_cast<double>(i % 9) - 4.0); break;
      default: P[i] = uni(-1, 1); break;
    }
  }
  k::checkerboard(n, P.data(), Q.data() + 1);
  ref_checkerboard(n, P.data(), Q2.data() + 1);
  for (long i = 0; i < n + 2; ++i)
    CHECK(same(Q[i], Q2[i]), "checkerboard n=%ld slot %ld: %.17g, reference %.17g", n, i, Q[i], Q2[i]);
  // uncheck reads the padded Q, so the untouched slots must be finite: 0 at the ends.
  for (long i : {0L, 1L, 2L, n - 1, n, n + 1})
    if (i >= 0 && i < n + 2) Q[i] = Q2[i] = 0.0;
  std::vector<double> P2 = P;
  k::uncheck(n, P.data(), Q.data() + 1, 0.125);
  ref_uncheck(n, P2.data(), Q2.data() + 1, 0.125);
  for (long i = 0; i < n; ++i)
    CHECK(same(P[i], P2[i]), "uncheck n=%ld node %ld: %.17g, reference %.17g", n, i, P[i], P2[i]);
}

int main() {
#ifdef KERNEL_LEVEL
  __builtin_cpu_init();
  if (!__builtin_cpu_supports(KERNEL_LEVEL)) {
    std::printf("kernels built for %s: this CPU cannot run them, skipped\n", KERNEL_LEVEL);
    return 77;
  }
  std::printf("kernels built for %s alone\n", KERNEL_LEVEL);
#else
  std::printf("kernels as dispatched: the %s clone\n", k::dispatched_level());
#endif
  std::vector<long> lengths;
  for (long n = 0; n <= 64; ++n) lengths.push_back(n);
  for (long n : {127L, 1000L, 1764L, 4099L, 100003L}) lengths.push_back(n);
  for (int rep = 0; rep < 4; ++rep)
    for (long n : lengths) {
      test_rest_contact(n);
      test_source(n);
      test_checkerboard_uncheck(n);
    }
  if (failures) {
    std::fprintf(stderr, "%d kernel mismatches\n", failures);
    return 1;
  }
  std::printf("rest_contact, source, checkerboard, uncheck: %zu lengths x 4, all match the scalar reference\n",
              lengths.size());
  return 0;
}
