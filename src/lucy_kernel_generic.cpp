/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

#include "lucy_kernel_generic.h"

#include "memory.h"

#include <cmath>

using namespace LAMMPS_NS;

/* ----------------------------------------------------------------------
   the loop of both forms, inlined into each so that the compiler generates
   it once for each target and dimension (in 2d, z is never read); fxj, fyj
   and fzj have room for every neighbor of an atom
------------------------------------------------------------------------- */

namespace {
template <int DIM>
inline __attribute__((always_inline)) void list_forces(const double *x, double *f,
                                                       const LucyHalfList &list, int jlimit,
                                                       double hinv, double fcoeff,
                                                       double *__restrict fxj,
                                                       double *__restrict fyj,
                                                       double *__restrict fzj)
{
  for (int ii = 0; ii < list.inum; ii++) {
    const int i = list.ilist[ii];
    const int *const jlist = list.firstneigh[i];
    const int jnum = list.numneigh[i];
    const double xtmp = x[3 * i];
    const double ytmp = x[3 * i + 1];
    const double ztmp = DIM == 3 ? x[3 * i + 2] : 0.0;

    // gather the separations (GCC does not vectorize this strided gather) ...
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj];
      fxj[jj] = xtmp - x[3 * j];
      fyj[jj] = ytmp - x[3 * j + 1];
      if (DIM == 3) fzj[jj] = ztmp - x[3 * j + 2];
    }

    // ... then the arithmetic, sqrt included, runs on contiguous arrays
#pragma omp simd
    for (int jj = 0; jj < jnum; jj++) {
      const double delx = fxj[jj];
      const double dely = fyj[jj];
      double rsq = delx * delx + dely * dely;
      if (DIM == 3) rsq += fzj[jj] * fzj[jj];
      const double u = 1.0 - sqrt(rsq) * hinv;
      const double w = u > 0.0 ? u : 0.0;
      const double fpair = fcoeff * w * w;
      fxj[jj] = delx * fpair;
      fyj[jj] = dely * fpair;
      if (DIM == 3) fzj[jj] *= fpair;
    }

    double fx = 0.0, fy = 0.0, fz = 0.0;
    for (int jj = 0; jj < jnum; jj++) {
      fx += fxj[jj];
      fy += fyj[jj];
      if (DIM == 3) fz += fzj[jj];
      const int j = jlist[jj];
      if (j < jlimit) {
        f[3 * j] -= fxj[jj];
        f[3 * j + 1] -= fyj[jj];
        if (DIM == 3) f[3 * j + 2] -= fzj[jj];
      }
    }
    f[3 * i] += fx;
    f[3 * i + 1] += fy;
    if (DIM == 3) f[3 * i + 2] += fz;
  }
}
}    // namespace

/* ---------------------------------------------------------------------- */

LucyKernelGeneric::LucyKernelGeneric(LAMMPS *lmp) :
    LucyKernel(lmp), maxpairbuf(0), fxbuf(nullptr), fybuf(nullptr), fzbuf(nullptr)
{
}

/* ---------------------------------------------------------------------- */

LucyKernelGeneric::~LucyKernelGeneric()
{
  memory->destroy(fxbuf);
  memory->destroy(fybuf);
  memory->destroy(fzbuf);
}

/* ---------------------------------------------------------------------- */

void LucyKernelGeneric::reserve(int maxneigh)
{
  if (maxneigh > maxpairbuf) {
    maxpairbuf = maxneigh;
    memory->grow(fxbuf, maxpairbuf, "pair:fxbuf");
    memory->grow(fybuf, maxpairbuf, "pair:fybuf");
    memory->grow(fzbuf, maxpairbuf, "pair:fzbuf");
  }
}

/* ---------------------------------------------------------------------- */

double LucyKernelGeneric::memory_usage() const
{
  return 3.0 * maxpairbuf * sizeof(double);
}

/* ---------------------------------------------------------------------- */

void LucyKernelGeneric::forces(int dimension, const double *x, double *f,
                               const LucyHalfList &list, int jlimit, double hinv, double fcoeff)
{
  if (dimension == 3)
    list_forces<3>(x, f, list, jlimit, hinv, fcoeff, fxbuf, fybuf, fzbuf);
  else
    list_forces<2>(x, f, list, jlimit, hinv, fcoeff, fxbuf, fybuf, fzbuf);
}

/* ---------------------------------------------------------------------- */

#if defined(__x86_64__)

// the target attribute, not -mavx2 -mfma for this file: with those flags, the inline
// functions of the headers included here would be compiled for AVX2 too, and the linker
// may keep such a copy for the callers of the whole plugin, which also run on older CPUs
namespace {
template <int DIM>
__attribute__((target("avx2,fma"))) void list_forces_avx2(const double *x, double *f,
                                                          const LucyHalfList &list, int jlimit,
                                                          double hinv, double fcoeff,
                                                          double *fxj, double *fyj, double *fzj)
{
  list_forces<DIM>(x, f, list, jlimit, hinv, fcoeff, fxj, fyj, fzj);
}
}    // namespace

void LucyKernelAVX2::forces(int dimension, const double *x, double *f, const LucyHalfList &list,
                            int jlimit, double hinv, double fcoeff)
{
  if (dimension == 3)
    list_forces_avx2<3>(x, f, list, jlimit, hinv, fcoeff, fxbuf, fybuf, fzbuf);
  else
    list_forces_avx2<2>(x, f, list, jlimit, hinv, fcoeff, fxbuf, fybuf, fzbuf);
}
#endif
