/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   the cluster kernel (LucyClusterList), AVX2 + FMA: the 4 atoms of an
   i-cluster in one register per coordinate, those of a j-cluster in
   another, and the 16 pairs in 4 rotations: rotation r pairs lane k of
   the i-cluster with atom k ^ r of the j-cluster (the j registers
   permuted in-lane for r = 1, across the halves for r = 2, both for
   r = 3), so that no lane ever gathers.  The forces on the j-cluster are
   permuted back, summed and subtracted in cluster order; those on the
   i-cluster stay in registers over its j-clusters.  The 16-bit mask of a
   cluster pair selects the pairs that count (bit 4 r + k); a pair beyond
   the cutoff gets w = 0 as in the other kernels.
------------------------------------------------------------------------- */

#include "lucy_cluster_list.h"

#if defined(__x86_64__)

#include <immintrin.h>

#include <algorithm>

using namespace LAMMPS_NS;

// the target attributes, not -mavx2 for this file: see lucy_kernel_2d_generic.cpp

namespace {

// lane k all ones where bit k of the 4-bit index is set
struct LaneMasks {
  alignas(32) long long lanes[16][4];
  LaneMasks() : lanes()
  {
    for (int m = 0; m < 16; m++)
      for (int k = 0; k < 4; k++) lanes[m][k] = (m >> k & 1) ? -1LL : 0LL;
  }
};
const LaneMasks LANE_MASKS;

struct PairForce {
  __m256d fx, fy;
};

__attribute__((target("avx2,fma"), always_inline)) inline PairForce rotation(
    __m256d xi, __m256d yi, __m256d xj, __m256d yj, unsigned lanes, __m256d hinv,
    __m256d fcoeff)
{
  const __m256d delx = _mm256_sub_pd(xi, xj);
  const __m256d dely = _mm256_sub_pd(yi, yj);
  const __m256d r = _mm256_sqrt_pd(_mm256_fmadd_pd(delx, delx, _mm256_mul_pd(dely, dely)));
  const __m256d w = _mm256_max_pd(_mm256_fnmadd_pd(r, hinv, _mm256_set1_pd(1.0)),
                                  _mm256_setzero_pd());
  const __m256d keep = _mm256_load_pd((const double *) LANE_MASKS.lanes[lanes]);
  const __m256d fpair = _mm256_and_pd(_mm256_mul_pd(_mm256_mul_pd(fcoeff, w), w), keep);
  return {_mm256_mul_pd(delx, fpair), _mm256_mul_pd(dely, fpair)};
}

// lane k of the result: lane k ^ 1 of v (in-lane), lane k ^ 2 (across the halves)
__attribute__((target("avx2,fma"), always_inline)) inline __m256d swap1(__m256d v)
{
  return _mm256_permute_pd(v, 0x5);
}

__attribute__((target("avx2,fma"), always_inline)) inline __m256d swap2(__m256d v)
{
  return _mm256_permute2f128_pd(v, v, 0x01);
}

__attribute__((target("avx2,fma"))) void cluster_forces_avx2(const double *xy, double *fxy,
                                                             int nclusters,
                                                             const LucyClusterList &list,
                                                             double hinv_, double fcoeff_)
{
  std::fill(fxy, fxy + 8 * (size_t) nclusters, 0.0);
  const __m256d hinv = _mm256_set1_pd(hinv_);
  const __m256d fcoeff = _mm256_set1_pd(fcoeff_);
  const int *const jc = list.jc.data();
  const uint16_t *const masks = list.mask.data();

  for (size_t n = 0; n < list.ci.size(); n++) {
    const int I = list.ci[n];
    const __m256d xi = _mm256_loadu_pd(xy + 8 * I);
    const __m256d yi = _mm256_loadu_pd(xy + 8 * I + 4);
    __m256d fxi = _mm256_setzero_pd(), fyi = fxi;
    for (int e = list.start[n]; e < list.start[n + 1]; e++) {
      const int J = jc[e];
      const unsigned m = masks[e];
      const __m256d xj0 = _mm256_loadu_pd(xy + 8 * J);
      const __m256d yj0 = _mm256_loadu_pd(xy + 8 * J + 4);
      const __m256d xj2 = swap2(xj0), yj2 = swap2(yj0);
      const PairForce p0 = rotation(xi, yi, xj0, yj0, m & 15u, hinv, fcoeff);
      const PairForce p1 = rotation(xi, yi, swap1(xj0), swap1(yj0), m >> 4 & 15u, hinv, fcoeff);
      const PairForce p2 = rotation(xi, yi, xj2, yj2, m >> 8 & 15u, hinv, fcoeff);
      const PairForce p3 = rotation(xi, yi, swap1(xj2), swap1(yj2), m >> 12, hinv, fcoeff);
      fxi = _mm256_add_pd(_mm256_add_pd(fxi, _mm256_add_pd(p0.fx, p1.fx)),
                          _mm256_add_pd(p2.fx, p3.fx));
      fyi = _mm256_add_pd(_mm256_add_pd(fyi, _mm256_add_pd(p0.fy, p1.fy)),
                          _mm256_add_pd(p2.fy, p3.fy));
      // the j-cluster's forces in its own order: rotation r's lane k belongs to atom k ^ r
      const __m256d fxj = _mm256_add_pd(_mm256_add_pd(p0.fx, swap1(p1.fx)),
                                        swap2(_mm256_add_pd(p2.fx, swap1(p3.fx))));
      const __m256d fyj = _mm256_add_pd(_mm256_add_pd(p0.fy, swap1(p1.fy)),
                                        swap2(_mm256_add_pd(p2.fy, swap1(p3.fy))));
      _mm256_storeu_pd(fxy + 8 * J, _mm256_sub_pd(_mm256_loadu_pd(fxy + 8 * J), fxj));
      _mm256_storeu_pd(fxy + 8 * J + 4, _mm256_sub_pd(_mm256_loadu_pd(fxy + 8 * J + 4), fyj));
    }
    _mm256_storeu_pd(fxy + 8 * I, _mm256_add_pd(_mm256_loadu_pd(fxy + 8 * I), fxi));
    _mm256_storeu_pd(fxy + 8 * I + 4, _mm256_add_pd(_mm256_loadu_pd(fxy + 8 * I + 4), fyi));
  }
}

}    // namespace

/* ---------------------------------------------------------------------- */

void LAMMPS_NS::lucy_cluster_forces_2d_avx2(LucyClusterList &list, double hinv, double fcoeff)
{
  cluster_forces_avx2(list.xy.data(), list.fxy.data(), list.nclusters, list, hinv, fcoeff);
}

#endif
