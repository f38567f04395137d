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
   the cutoff gets w = 0 as in the other kernels.  The ev form (the steps
   with energy or virial) computes the same forces in the same order and
   sums each atom's pair energies and virials the same way, to both
   clusters of a pair (they are even in i and j).
------------------------------------------------------------------------- */

#include "lucy_cluster_list.h"

#if defined(__x86_64__)

#include <immintrin.h>

#include <algorithm>

using namespace LAMMPS_NS;

// the target attributes, not -mavx2 for this file: see lucy_kernel_generic.cpp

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

// the terms of one rotation's 4 pairs, per lane: the force on the i-cluster's atom and, in
// the ev form, the pair's energy and virial (zero for a pair that does not count)
struct PairTerms {
  __m256d fx, fy;
  __m256d e, vxx, vyy, vxy;
};

struct Coefficients {
  __m256d hinv, fcoeff, ecoeff, cutsq;
};

template <int EVFLAG>
__attribute__((target("avx2,fma"), always_inline)) inline PairTerms
rotation(__m256d xi, __m256d yi, __m256d xj, __m256d yj, unsigned lanes, const Coefficients &c)
{
  PairTerms p;
  const __m256d delx = _mm256_sub_pd(xi, xj);
  const __m256d dely = _mm256_sub_pd(yi, yj);
  const __m256d rsq = _mm256_fmadd_pd(delx, delx, _mm256_mul_pd(dely, dely));
  const __m256d r = _mm256_sqrt_pd(rsq);
  const __m256d w =
      _mm256_max_pd(_mm256_fnmadd_pd(r, c.hinv, _mm256_set1_pd(1.0)), _mm256_setzero_pd());
  const __m256d keep = _mm256_load_pd((const double *) LANE_MASKS.lanes[lanes]);
  const __m256d fpair = _mm256_and_pd(_mm256_mul_pd(_mm256_mul_pd(c.fcoeff, w), w), keep);
  p.fx = _mm256_mul_pd(delx, fpair);
  p.fy = _mm256_mul_pd(dely, fpair);
  if (EVFLAG) {
    // eval() tallies the pairs with rsq < cutsq only; the forces take every pair that counts
    // (w = 0 beyond h)
    const __m256d tallied = _mm256_and_pd(keep, _mm256_cmp_pd(rsq, c.cutsq, _CMP_LT_OQ));
    const __m256d s = _mm256_mul_pd(r, c.hinv);
    const __m256d w3 = _mm256_mul_pd(_mm256_mul_pd(w, w), w);
    const __m256d phi = _mm256_mul_pd(
        _mm256_mul_pd(c.ecoeff, _mm256_fmadd_pd(_mm256_set1_pd(3.0), s, _mm256_set1_pd(1.0))), w3);
    const __m256d fv = _mm256_and_pd(fpair, tallied);
    p.e = _mm256_and_pd(phi, tallied);
    p.vxx = _mm256_mul_pd(_mm256_mul_pd(delx, delx), fv);
    p.vyy = _mm256_mul_pd(_mm256_mul_pd(dely, dely), fv);
    p.vxy = _mm256_mul_pd(_mm256_mul_pd(delx, dely), fv);
  }
  return p;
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

// the i-cluster's sum plus the 4 rotations' lanes (lane k: atom k) ...
__attribute__((target("avx2,fma"), always_inline)) inline __m256d
i_sum(__m256d sum, __m256d a0, __m256d a1, __m256d a2, __m256d a3)
{
  return _mm256_add_pd(_mm256_add_pd(sum, _mm256_add_pd(a0, a1)), _mm256_add_pd(a2, a3));
}

// ... and for the j-cluster in its own order: rotation r's lane k belongs to atom k ^ r
__attribute__((target("avx2,fma"), always_inline)) inline __m256d j_sum(__m256d a0, __m256d a1,
                                                                        __m256d a2, __m256d a3)
{
  return _mm256_add_pd(_mm256_add_pd(a0, swap1(a1)), swap2(_mm256_add_pd(a2, swap1(a3))));
}

__attribute__((target("avx2,fma"), always_inline)) inline void add_to(double *at, __m256d v)
{
  _mm256_storeu_pd(at, _mm256_add_pd(_mm256_loadu_pd(at), v));
}

// EVFLAG: also the energy and virial sums eng_vxy, vxx_vyy; the forces are the same
// operations in the same order either way
template <int EVFLAG>
__attribute__((target("avx2,fma"))) void
cluster_forces_avx2(LucyClusterList &list, double hinv, double fcoeff, double ecoeff, double cutsq)
{
  const Coefficients c = {_mm256_set1_pd(hinv), _mm256_set1_pd(fcoeff), _mm256_set1_pd(ecoeff),
                          _mm256_set1_pd(cutsq)};
  const double *const xy = list.xy.data();
  double *const fxy = list.fxy.data();
  double *const eng_vxy = EVFLAG ? list.eng_vxy.data() : nullptr;
  double *const vxx_vyy = EVFLAG ? list.vxx_vyy.data() : nullptr;
  const size_t nvalues = 8 * (size_t) list.nclusters;
  std::fill(fxy, fxy + nvalues, 0.0);
  if (EVFLAG) {
    std::fill(eng_vxy, eng_vxy + nvalues, 0.0);
    std::fill(vxx_vyy, vxx_vyy + nvalues, 0.0);
  }
  const int *const jc = list.jc.data();
  const uint16_t *const masks = list.mask.data();

  for (size_t n = 0; n < list.ci.size(); n++) {
    const int I = list.ci[n];
    const __m256d xi = _mm256_loadu_pd(xy + 8 * I);
    const __m256d yi = _mm256_loadu_pd(xy + 8 * I + 4);
    __m256d fxi = _mm256_setzero_pd(), fyi = fxi;
    __m256d ei = fxi, vxxi = fxi, vyyi = fxi, vxyi = fxi;
    for (int e = list.start[n]; e < list.start[n + 1]; e++) {
      const int J = jc[e];
      const unsigned m = masks[e];
      const __m256d xj0 = _mm256_loadu_pd(xy + 8 * J);
      const __m256d yj0 = _mm256_loadu_pd(xy + 8 * J + 4);
      const __m256d xj2 = swap2(xj0), yj2 = swap2(yj0);
      const PairTerms p0 = rotation<EVFLAG>(xi, yi, xj0, yj0, m & 15u, c);
      const PairTerms p1 = rotation<EVFLAG>(xi, yi, swap1(xj0), swap1(yj0), m >> 4 & 15u, c);
      const PairTerms p2 = rotation<EVFLAG>(xi, yi, xj2, yj2, m >> 8 & 15u, c);
      const PairTerms p3 = rotation<EVFLAG>(xi, yi, swap1(xj2), swap1(yj2), m >> 12, c);
      fxi = i_sum(fxi, p0.fx, p1.fx, p2.fx, p3.fx);
      fyi = i_sum(fyi, p0.fy, p1.fy, p2.fy, p3.fy);
      const __m256d fxj = j_sum(p0.fx, p1.fx, p2.fx, p3.fx);
      const __m256d fyj = j_sum(p0.fy, p1.fy, p2.fy, p3.fy);
      _mm256_storeu_pd(fxy + 8 * J, _mm256_sub_pd(_mm256_loadu_pd(fxy + 8 * J), fxj));
      _mm256_storeu_pd(fxy + 8 * J + 4, _mm256_sub_pd(_mm256_loadu_pd(fxy + 8 * J + 4), fyj));
      if (EVFLAG) {
        ei = i_sum(ei, p0.e, p1.e, p2.e, p3.e);
        vxxi = i_sum(vxxi, p0.vxx, p1.vxx, p2.vxx, p3.vxx);
        vyyi = i_sum(vyyi, p0.vyy, p1.vyy, p2.vyy, p3.vyy);
        vxyi = i_sum(vxyi, p0.vxy, p1.vxy, p2.vxy, p3.vxy);
        add_to(eng_vxy + 8 * J, j_sum(p0.e, p1.e, p2.e, p3.e));
        add_to(eng_vxy + 8 * J + 4, j_sum(p0.vxy, p1.vxy, p2.vxy, p3.vxy));
        add_to(vxx_vyy + 8 * J, j_sum(p0.vxx, p1.vxx, p2.vxx, p3.vxx));
        add_to(vxx_vyy + 8 * J + 4, j_sum(p0.vyy, p1.vyy, p2.vyy, p3.vyy));
      }
    }
    add_to(fxy + 8 * I, fxi);
    add_to(fxy + 8 * I + 4, fyi);
    if (EVFLAG) {
      add_to(eng_vxy + 8 * I, ei);
      add_to(eng_vxy + 8 * I + 4, vxyi);
      add_to(vxx_vyy + 8 * I, vxxi);
      add_to(vxx_vyy + 8 * I + 4, vyyi);
    }
  }
}

}    // namespace

/* ---------------------------------------------------------------------- */

void LAMMPS_NS::lucy_cluster_forces_2d_avx2(LucyClusterList &list, double hinv, double fcoeff)
{
  cluster_forces_avx2<0>(list, hinv, fcoeff, 0.0, 0.0);
}

/* ---------------------------------------------------------------------- */

void LAMMPS_NS::lucy_cluster_forces_ev_2d_avx2(LucyClusterList &list, double hinv, double fcoeff,
                                               double ecoeff, double cutsq)
{
  list.eng_vxy.resize(list.fxy.size());
  list.vxx_vyy.resize(list.fxy.size());
  cluster_forces_avx2<1>(list, hinv, fcoeff, ecoeff, cutsq);
}

#endif
