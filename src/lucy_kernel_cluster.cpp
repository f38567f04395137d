/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   the cluster kernel (LucyClusterList), AVX2 + FMA, in 2d and 3d (a
   template on the dimension): the 4 atoms of an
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
// the ev form, the pair's energy and virial (zero for a pair that does not count); z and
// the virial terms with z in 3d only
struct PairTerms {
  __m256d fx, fy, fz;
  __m256d e, vxx, vyy, vzz, vxy, vxz, vyz;
};

struct Coefficients {
  __m256d hinv, fcoeff, ecoeff, cutsq;
};

template <int EVFLAG, int DIM>
__attribute__((target("avx2,fma"), always_inline)) inline PairTerms rotation(
    __m256d xi, __m256d yi, __m256d zi, __m256d xj, __m256d yj, __m256d zj, unsigned lanes,
    const Coefficients &c)
{
  PairTerms p;
  const __m256d delx = _mm256_sub_pd(xi, xj);
  const __m256d dely = _mm256_sub_pd(yi, yj);
  const __m256d delz = DIM == 3 ? _mm256_sub_pd(zi, zj) : _mm256_setzero_pd();
  __m256d rsq = _mm256_fmadd_pd(delx, delx, _mm256_mul_pd(dely, dely));
  if (DIM == 3) rsq = _mm256_fmadd_pd(delz, delz, rsq);
  const __m256d r = _mm256_sqrt_pd(rsq);
  const __m256d w = _mm256_max_pd(_mm256_fnmadd_pd(r, c.hinv, _mm256_set1_pd(1.0)),
                                  _mm256_setzero_pd());
  const __m256d keep = _mm256_load_pd((const double *) LANE_MASKS.lanes[lanes]);
  const __m256d fpair = _mm256_and_pd(_mm256_mul_pd(_mm256_mul_pd(c.fcoeff, w), w), keep);
  p.fx = _mm256_mul_pd(delx, fpair);
  p.fy = _mm256_mul_pd(dely, fpair);
  if (DIM == 3) p.fz = _mm256_mul_pd(delz, fpair);
  if (EVFLAG) {
    // eval() tallies the pairs with rsq < cutsq only; the forces take every pair that counts
    // (w = 0 beyond h)
    const __m256d tallied = _mm256_and_pd(keep, _mm256_cmp_pd(rsq, c.cutsq, _CMP_LT_OQ));
    const __m256d s = _mm256_mul_pd(r, c.hinv);
    const __m256d w3 = _mm256_mul_pd(_mm256_mul_pd(w, w), w);
    const __m256d phi = _mm256_mul_pd(
        _mm256_mul_pd(c.ecoeff, _mm256_fmadd_pd(_mm256_set1_pd(3.0), s, _mm256_set1_pd(1.0))),
        w3);
    const __m256d fv = _mm256_and_pd(fpair, tallied);
    p.e = _mm256_and_pd(phi, tallied);
    p.vxx = _mm256_mul_pd(_mm256_mul_pd(delx, delx), fv);
    p.vyy = _mm256_mul_pd(_mm256_mul_pd(dely, dely), fv);
    p.vxy = _mm256_mul_pd(_mm256_mul_pd(delx, dely), fv);
    if (DIM == 3) {
      p.vzz = _mm256_mul_pd(_mm256_mul_pd(delz, delz), fv);
      p.vxz = _mm256_mul_pd(_mm256_mul_pd(delx, delz), fv);
      p.vyz = _mm256_mul_pd(_mm256_mul_pd(dely, delz), fv);
    }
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
__attribute__((target("avx2,fma"), always_inline)) inline __m256d i_sum(__m256d sum, __m256d a0,
                                                                        __m256d a1, __m256d a2,
                                                                        __m256d a3)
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

// the i-cluster's sums and the j-cluster's of the pair terms' member T over the 4 rotations
#define LUCY_I_SUM(sum, T) sum = i_sum(sum, p0.T, p1.T, p2.T, p3.T)
#define LUCY_J_SUM(T) j_sum(p0.T, p1.T, p2.T, p3.T)

// EVFLAG: also the energy and virial sums ev; the forces are the same operations in the same
// order either way
template <int EVFLAG, int DIM>
__attribute__((target("avx2,fma"))) void cluster_forces_avx2(LucyClusterList &list, double hinv,
                                                             double fcoeff, double ecoeff,
                                                             double cutsq)
{
  constexpr int S = 4 * DIM;                   // values per cluster in xyz, fxyz
  constexpr int EVS = 4 * (DIM == 2 ? 4 : 7);    // and in ev
  const Coefficients c = {_mm256_set1_pd(hinv), _mm256_set1_pd(fcoeff), _mm256_set1_pd(ecoeff),
                          _mm256_set1_pd(cutsq)};
  const double *const xyz = list.xyz.data();
  double *const fxyz = list.fxyz.data();
  double *const ev = EVFLAG ? list.ev.data() : nullptr;
  std::fill(fxyz, fxyz + S * (size_t) list.nclusters, 0.0);
  if (EVFLAG) std::fill(ev, ev + EVS * (size_t) list.nclusters, 0.0);
  const int *const jc = list.jc.data();
  const uint16_t *const masks = list.mask.data();
  const __m256d zero = _mm256_setzero_pd();

  for (size_t n = 0; n < list.ci.size(); n++) {
    const int I = list.ci[n];
    const __m256d xi = _mm256_loadu_pd(xyz + S * I);
    const __m256d yi = _mm256_loadu_pd(xyz + S * I + 4);
    const __m256d zi = DIM == 3 ? _mm256_loadu_pd(xyz + S * I + 8) : zero;
    __m256d fxi = zero, fyi = zero, fzi = zero;
    __m256d ei = zero, vxxi = zero, vyyi = zero, vzzi = zero, vxyi = zero, vxzi = zero,
            vyzi = zero;
    for (int e = list.start[n]; e < list.start[n + 1]; e++) {
      const int J = jc[e];
      const unsigned m = masks[e];
      const __m256d xj0 = _mm256_loadu_pd(xyz + S * J);
      const __m256d yj0 = _mm256_loadu_pd(xyz + S * J + 4);
      const __m256d zj0 = DIM == 3 ? _mm256_loadu_pd(xyz + S * J + 8) : zero;
      const __m256d xj2 = swap2(xj0), yj2 = swap2(yj0), zj2 = DIM == 3 ? swap2(zj0) : zero;
      const PairTerms p0 = rotation<EVFLAG, DIM>(xi, yi, zi, xj0, yj0, zj0, m & 15u, c);
      const PairTerms p1 = rotation<EVFLAG, DIM>(xi, yi, zi, swap1(xj0), swap1(yj0),
                                                 DIM == 3 ? swap1(zj0) : zero, m >> 4 & 15u, c);
      const PairTerms p2 = rotation<EVFLAG, DIM>(xi, yi, zi, xj2, yj2, zj2, m >> 8 & 15u, c);
      const PairTerms p3 = rotation<EVFLAG, DIM>(xi, yi, zi, swap1(xj2), swap1(yj2),
                                                 DIM == 3 ? swap1(zj2) : zero, m >> 12, c);
      LUCY_I_SUM(fxi, fx);
      LUCY_I_SUM(fyi, fy);
      const __m256d fxj = LUCY_J_SUM(fx);
      const __m256d fyj = LUCY_J_SUM(fy);
      _mm256_storeu_pd(fxyz + S * J, _mm256_sub_pd(_mm256_loadu_pd(fxyz + S * J), fxj));
      _mm256_storeu_pd(fxyz + S * J + 4, _mm256_sub_pd(_mm256_loadu_pd(fxyz + S * J + 4), fyj));
      if (DIM == 3) {
        LUCY_I_SUM(fzi, fz);
        const __m256d fzj = LUCY_J_SUM(fz);
        _mm256_storeu_pd(fxyz + S * J + 8, _mm256_sub_pd(_mm256_loadu_pd(fxyz + S * J + 8), fzj));
      }
      if (EVFLAG) {
        double *const evj = ev + EVS * J;
        LUCY_I_SUM(ei, e);
        LUCY_I_SUM(vxxi, vxx);
        LUCY_I_SUM(vyyi, vyy);
        LUCY_I_SUM(vxyi, vxy);
        add_to(evj, LUCY_J_SUM(e));
        add_to(evj + 4, LUCY_J_SUM(vxx));
        add_to(evj + 8, LUCY_J_SUM(vyy));
        if (DIM == 2) {
          add_to(evj + 12, LUCY_J_SUM(vxy));
        } else {
          LUCY_I_SUM(vzzi, vzz);
          LUCY_I_SUM(vxzi, vxz);
          LUCY_I_SUM(vyzi, vyz);
          add_to(evj + 12, LUCY_J_SUM(vzz));
          add_to(evj + 16, LUCY_J_SUM(vxy));
          add_to(evj + 20, LUCY_J_SUM(vxz));
          add_to(evj + 24, LUCY_J_SUM(vyz));
        }
      }
    }
    add_to(fxyz + S * I, fxi);
    add_to(fxyz + S * I + 4, fyi);
    if (DIM == 3) add_to(fxyz + S * I + 8, fzi);
    if (EVFLAG) {
      double *const evi = ev + EVS * I;
      add_to(evi, ei);
      add_to(evi + 4, vxxi);
      add_to(evi + 8, vyyi);
      if (DIM == 2) {
        add_to(evi + 12, vxyi);
      } else {
        add_to(evi + 12, vzzi);
        add_to(evi + 16, vxyi);
        add_to(evi + 20, vxzi);
        add_to(evi + 24, vyzi);
      }
    }
  }
}

#undef LUCY_I_SUM
#undef LUCY_J_SUM

}    // namespace

/* ---------------------------------------------------------------------- */

void LAMMPS_NS::lucy_cluster_forces_avx2(LucyClusterList &list, double hinv, double fcoeff)
{
  if (list.dim == 3)
    cluster_forces_avx2<0, 3>(list, hinv, fcoeff, 0.0, 0.0);
  else
    cluster_forces_avx2<0, 2>(list, hinv, fcoeff, 0.0, 0.0);
}

/* ---------------------------------------------------------------------- */

void LAMMPS_NS::lucy_cluster_forces_ev_avx2(LucyClusterList &list, double hinv, double fcoeff,
                                            double ecoeff, double cutsq)
{
  list.ev.resize((size_t) 4 * list.nev * list.nclusters);
  if (list.dim == 3)
    cluster_forces_avx2<1, 3>(list, hinv, fcoeff, ecoeff, cutsq);
  else
    cluster_forces_avx2<1, 2>(list, hinv, fcoeff, ecoeff, cutsq);
}

#endif
