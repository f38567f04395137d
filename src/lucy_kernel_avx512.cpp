/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

#include "lucy_kernel_avx512.h"

#if defined(__x86_64__)

#include <immintrin.h>

using namespace LAMMPS_NS;

// the target attributes, not -mavx512f for this file: see lucy_kernel_generic.cpp

// GCC 12 warns that the _mm512_undefined_pd() inside its own intrinsics is uninitialized
// (GCC bug 105593, fixed in GCC 13)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace {

// one atom's neighbors jj .. jj + 7 of its list: the pair forces (fx, fy, and fz in 3d),
// zero in the lanes past the list's end, and their neighbors' offsets 3 j in x and f
struct Chunk8 {
  __m512d fx, fy, fz;
  __m256i j3;
  __mmask8 owned;    // lanes whose neighbor takes the opposite force (j < jlimit)
};

template <int DIM>
__attribute__((target("avx512f,avx512vl"), always_inline)) inline Chunk8
chunk_forces(const double *x, const int *jlist, int left, __m512d xi, __m512d yi, __m512d zi,
             __m512d hinv, __m512d fcoeff, __m256i jlimit)
{
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d zero = _mm512_setzero_pd();
  const __mmask8 lanes = left >= 8 ? 0xFF : left <= 0 ? 0 : (__mmask8) ((1u << left) - 1u);
  const __m256i j = _mm256_maskz_loadu_epi32(lanes, jlist);
  const __m256i j3 = _mm256_add_epi32(j, _mm256_add_epi32(j, j));
  const __m512d delx = _mm512_sub_pd(xi, _mm512_mask_i32gather_pd(xi, lanes, j3, x, 8));
  const __m512d dely = _mm512_sub_pd(yi, _mm512_mask_i32gather_pd(yi, lanes, j3, x + 1, 8));
  const __m512d delz =
      DIM == 3 ? _mm512_sub_pd(zi, _mm512_mask_i32gather_pd(zi, lanes, j3, x + 2, 8)) : zero;
  // lanes past the list end have del = 0, hence w = 1: mask their force out
  __m512d rsq = _mm512_fmadd_pd(delx, delx, _mm512_mul_pd(dely, dely));
  if (DIM == 3) rsq = _mm512_fmadd_pd(delz, delz, rsq);
  const __m512d r = _mm512_sqrt_pd(rsq);
  const __m512d w = _mm512_max_pd(_mm512_fnmadd_pd(r, hinv, one), zero);
  const __m512d fpair = _mm512_maskz_mul_pd(lanes, fcoeff, _mm512_mul_pd(w, w));
  return {_mm512_mul_pd(delx, fpair), _mm512_mul_pd(dely, fpair),
          DIM == 3 ? _mm512_mul_pd(delz, fpair) : zero, j3,
          (__mmask8) (lanes & _mm256_cmplt_epi32_mask(j, jlimit))};
}

template <int DIM>
__attribute__((target("avx512f,avx512vl"), always_inline)) inline void
scatter_opposite(double *f, const Chunk8 &chunk)
{
  const __m512d zero = _mm512_setzero_pd();
  const __m512d fxj = _mm512_mask_i32gather_pd(zero, chunk.owned, chunk.j3, f, 8);
  const __m512d fyj = _mm512_mask_i32gather_pd(zero, chunk.owned, chunk.j3, f + 1, 8);
  _mm512_mask_i32scatter_pd(f, chunk.owned, chunk.j3, _mm512_sub_pd(fxj, chunk.fx), 8);
  _mm512_mask_i32scatter_pd(f + 1, chunk.owned, chunk.j3, _mm512_sub_pd(fyj, chunk.fy), 8);
  if (DIM == 3) {
    const __m512d fzj = _mm512_mask_i32gather_pd(zero, chunk.owned, chunk.j3, f + 2, 8);
    _mm512_mask_i32scatter_pd(f + 2, chunk.owned, chunk.j3, _mm512_sub_pd(fzj, chunk.fz), 8);
  }
}

template <int DIM>
__attribute__((target("avx512f,avx512vl"))) void
list_forces_avx512(const double *x, double *f, const LucyHalfList &list, int jlimit, double hinv,
                   double fcoeff)
{
  const __m512d vhinv = _mm512_set1_pd(hinv);
  const __m512d vfcoeff = _mm512_set1_pd(fcoeff);
  const __m256i vjlimit = _mm256_set1_epi32(jlimit);

  // atoms a and b = the next one (or a again, with no neighbors, at the end of the list)
  for (int ii = 0; ii < list.inum; ii += 2) {
    const int a = list.ilist[ii];
    const bool pair = ii + 1 < list.inum;
    const int b = pair ? list.ilist[ii + 1] : a;
    const int *const jlist_a = list.firstneigh[a];
    const int *const jlist_b = list.firstneigh[b];
    const int jnum_a = list.numneigh[a];
    const int jnum_b = pair ? list.numneigh[b] : 0;
    const __m512d xa = _mm512_set1_pd(x[3 * a]), ya = _mm512_set1_pd(x[3 * a + 1]);
    const __m512d xb = _mm512_set1_pd(x[3 * b]), yb = _mm512_set1_pd(x[3 * b + 1]);
    const __m512d za = _mm512_set1_pd(DIM == 3 ? x[3 * a + 2] : 0.0);
    const __m512d zb = _mm512_set1_pd(DIM == 3 ? x[3 * b + 2] : 0.0);
    __m512d fxa = _mm512_setzero_pd(), fya = fxa, fza = fxa, fxb = fxa, fyb = fxa, fzb = fxa;

    const int jnum = jnum_a > jnum_b ? jnum_a : jnum_b;
    for (int jj = 0; jj < jnum; jj += 8) {
      const Chunk8 ca =
          chunk_forces<DIM>(x, jlist_a + jj, jnum_a - jj, xa, ya, za, vhinv, vfcoeff, vjlimit);
      const Chunk8 cb =
          chunk_forces<DIM>(x, jlist_b + jj, jnum_b - jj, xb, yb, zb, vhinv, vfcoeff, vjlimit);
      fxa = _mm512_add_pd(fxa, ca.fx);
      fya = _mm512_add_pd(fya, ca.fy);
      fxb = _mm512_add_pd(fxb, cb.fx);
      fyb = _mm512_add_pd(fyb, cb.fy);
      if (DIM == 3) {
        fza = _mm512_add_pd(fza, ca.fz);
        fzb = _mm512_add_pd(fzb, cb.fz);
      }
      scatter_opposite<DIM>(f, ca);
      scatter_opposite<DIM>(f, cb);
    }
    f[3 * a] += _mm512_reduce_add_pd(fxa);
    f[3 * a + 1] += _mm512_reduce_add_pd(fya);
    if (DIM == 3) f[3 * a + 2] += _mm512_reduce_add_pd(fza);
    if (pair) {
      f[3 * b] += _mm512_reduce_add_pd(fxb);
      f[3 * b + 1] += _mm512_reduce_add_pd(fyb);
      if (DIM == 3) f[3 * b + 2] += _mm512_reduce_add_pd(fzb);
    }
  }
}

}    // namespace

#pragma GCC diagnostic pop

/* ---------------------------------------------------------------------- */

void LucyKernelAVX512::forces(int dimension, const double *x, double *f, const LucyHalfList &list,
                              int jlimit, double hinv, double fcoeff)
{
  if (dimension == 3)
    list_forces_avx512<3>(x, f, list, jlimit, hinv, fcoeff);
  else
    list_forces_avx512<2>(x, f, list, jlimit, hinv, fcoeff);
}

#endif
