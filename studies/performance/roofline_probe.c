/* The peaks of one core that bound pair lucy's kernel (studies/performance/roofline.py):
   AVX2 fused multiply-adds, AVX2 square roots (the one costly instruction of a Lucy pair),
   and the read bandwidth of arrays of a given size (the caches, then memory).
   Prints one line per figure: name, value, unit. */
#include <immintrin.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double seconds(void)
{
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* 12 independent chains: more than the FMA latency times the FMA pipes, so the pipes,
   not the latency, bound the rate */
__attribute__((target("avx2,fma"))) static double fma_gflops(long n)
{
  __m256d a0 = _mm256_set1_pd(1.0), a1 = _mm256_set1_pd(1.1), a2 = _mm256_set1_pd(1.2),
          a3 = _mm256_set1_pd(1.3), a4 = _mm256_set1_pd(1.4), a5 = _mm256_set1_pd(1.5),
          a6 = _mm256_set1_pd(1.6), a7 = _mm256_set1_pd(1.7), a8 = _mm256_set1_pd(1.8),
          a9 = _mm256_set1_pd(1.9), a10 = _mm256_set1_pd(2.0), a11 = _mm256_set1_pd(2.1);
  const __m256d b = _mm256_set1_pd(0.9999999), c = _mm256_set1_pd(1e-7);
  double t0 = seconds();
  for (long i = 0; i < n; i++) {
    a0 = _mm256_fmadd_pd(a0, b, c); a1 = _mm256_fmadd_pd(a1, b, c);
    a2 = _mm256_fmadd_pd(a2, b, c); a3 = _mm256_fmadd_pd(a3, b, c);
    a4 = _mm256_fmadd_pd(a4, b, c); a5 = _mm256_fmadd_pd(a5, b, c);
    a6 = _mm256_fmadd_pd(a6, b, c); a7 = _mm256_fmadd_pd(a7, b, c);
    a8 = _mm256_fmadd_pd(a8, b, c); a9 = _mm256_fmadd_pd(a9, b, c);
    a10 = _mm256_fmadd_pd(a10, b, c); a11 = _mm256_fmadd_pd(a11, b, c);
  }
  double t = seconds() - t0;
  __m256d s = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(a0, a1), _mm256_add_pd(a2, a3)),
                            _mm256_add_pd(_mm256_add_pd(a4, a5), _mm256_add_pd(a6, a7)));
  s = _mm256_add_pd(s, _mm256_add_pd(_mm256_add_pd(a8, a9), _mm256_add_pd(a10, a11)));
  double out[4];
  _mm256_storeu_pd(out, s);
  if (out[0] == 0.0) puts("");    // keeps the chains live
  return n * 12.0 * 4 * 2 / t * 1e-9;
}

/* square roots of 4 independent inputs per instruction, 8 instructions per iteration, the
   inputs stepped by additions off the roots' path: the square-root unit's throughput */
__attribute__((target("avx2,fma"))) static double sqrt_per_ns(long n)
{
  __m256d x[8], s[8];
  const __m256d step = _mm256_set1_pd(1e-9);
  for (int k = 0; k < 8; k++) {
    x[k] = _mm256_set1_pd(2.0 + k);
    s[k] = _mm256_setzero_pd();
  }
  double t0 = seconds();
  for (long i = 0; i < n; i++) {
    for (int k = 0; k < 8; k++) {
      s[k] = _mm256_add_pd(s[k], _mm256_sqrt_pd(x[k]));
      x[k] = _mm256_add_pd(x[k], step);
    }
  }
  double t = seconds() - t0;
  double out[4];
  _mm256_storeu_pd(out, _mm256_add_pd(s[0], s[7]));
  if (out[0] == 0.0) puts("");
  return n * 8.0 * 4 / t * 1e-9;
}

/* repeated sums over an array of `bytes`: read bandwidth from where it fits */
__attribute__((target("avx2,fma"))) static double read_gbytes(size_t bytes, double total)
{
  size_t n = bytes / sizeof(double);
  double *a = aligned_alloc(64, n * sizeof(double));
  for (size_t i = 0; i < n; i++) a[i] = 1.0 / (1 + i);
  long passes = (long) (total / bytes) + 1;
  __m256d s0 = _mm256_setzero_pd(), s1 = s0, s2 = s0, s3 = s0;
  double t0 = seconds();
  for (long p = 0; p < passes; p++)
    for (size_t i = 0; i + 16 <= n; i += 16) {
      s0 = _mm256_add_pd(s0, _mm256_load_pd(a + i));
      s1 = _mm256_add_pd(s1, _mm256_load_pd(a + i + 4));
      s2 = _mm256_add_pd(s2, _mm256_load_pd(a + i + 8));
      s3 = _mm256_add_pd(s3, _mm256_load_pd(a + i + 12));
    }
  double t = seconds() - t0;
  double out[4];
  _mm256_storeu_pd(out, _mm256_add_pd(_mm256_add_pd(s0, s1), _mm256_add_pd(s2, s3)));
  if (out[0] == 0.0) puts("");
  free(a);
  return passes * (double) (n / 16 * 16) * sizeof(double) / t * 1e-9;
}

int main(void)
{
  printf("fma %.3f GFLOP/s\n", fma_gflops(400000000L));
  printf("sqrt %.4f per ns\n", sqrt_per_ns(40000000L));
  const size_t kib[] = {16, 256, 4096, 262144};
  for (int k = 0; k < 4; k++)
    printf("read_%zuKiB %.2f GB/s\n", kib[k], read_gbytes(kib[k] * 1024, 2e10));
  return 0;
}
