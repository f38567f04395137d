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
   it once for each target; fxj and fyj have room for every neighbor of an
   atom
------------------------------------------------------------------------- */

namespace {
inline __attribute__((always_inline)) void list_forces_2d(const double *x, double *f,
                                                          const LucyHalfList &list, int jlimit,
                                                          double hinv, double fcoeff,
                                                          double *__restrict fxj,
                                                          double *__restrict fyj)
{
  for (int ii = 0; ii < list.inum; ii++) {
    const int i = list.ilist[ii];
    const int *const jlist = list.firstneigh[i];
    const int jnum = list.numneigh[i];
    const double xtmp = x[3 * i];
    const double ytmp = x[3 * i + 1];

    // gather the separations (GCC does not vectorize this strided gather) ...
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj];
      fxj[jj] = xtmp - x[3 * j];
      fyj[jj] = ytmp - x[3 * j + 1];
    }

    // ... then the arithmetic, sqrt included, runs on contiguous arrays
#pragma omp simd
    for (int jj = 0; jj < jnum; jj++) {
      const double delx = fxj[jj];
      const double dely = fyj[jj];
      const double u = 1.0 - sqrt(delx * delx + dely * dely) * hinv;
      const double w = u > 0.0 ? u : 0.0;
      const double fpair = fcoeff * w * w;
      fxj[jj] = delx * fpair;
      fyj[jj] = dely * fpair;
    }

    double fx = 0.0, fy = 0.0;
    for (int jj = 0; jj < jnum; jj++) {
      fx += fxj[jj];
      fy += fyj[jj];
      const int j = jlist[jj];
      if (j < jlimit) {
        f[3 * j] -= fxj[jj];
        f[3 * j + 1] -= fyj[jj];
      }
    }
    f[3 * i] += fx;
    f[3 * i + 1] += fy;
  }
}
}    // namespace

/* ---------------------------------------------------------------------- */

LucyKernelGeneric::LucyKernelGeneric(LAMMPS *lmp) :
    LucyKernel(lmp), maxpairbuf(0), fxbuf(nullptr), fybuf(nullptr)
{
}

/* ---------------------------------------------------------------------- */

LucyKernelGeneric::~LucyKernelGeneric()
{
  memory->destroy(fxbuf);
  memory->destroy(fybuf);
}

/* ---------------------------------------------------------------------- */

void LucyKernelGeneric::reserve(int maxneigh)
{
  if (maxneigh > maxpairbuf) {
    maxpairbuf = maxneigh;
    memory->grow(fxbuf, maxpairbuf, "pair:fxbuf");
    memory->grow(fybuf, maxpairbuf, "pair:fybuf");
  }
}

/* ---------------------------------------------------------------------- */

double LucyKernelGeneric::memory_usage() const
{
  return 2.0 * maxpairbuf * sizeof(double);
}

/* ---------------------------------------------------------------------- */

void LucyKernelGeneric::forces(const double *x, double *f, const LucyHalfList &list,
                                 int jlimit, double hinv, double fcoeff)
{
  list_forces_2d(x, f, list, jlimit, hinv, fcoeff, fxbuf, fybuf);
}

/* ---------------------------------------------------------------------- */

#if defined(__x86_64__)

// the target attribute, not -mavx2 -mfma for this file: with those flags, the inline
// functions of the headers included here would be compiled for AVX2 too, and the linker
// may keep such a copy for the callers of the whole plugin, which also run on older CPUs
namespace {
__attribute__((target("avx2,fma"))) void list_forces_2d_avx2(const double *x, double *f,
                                                             const LucyHalfList &list,
                                                             int jlimit, double hinv,
                                                             double fcoeff, double *fxj,
                                                             double *fyj)
{
  list_forces_2d(x, f, list, jlimit, hinv, fcoeff, fxj, fyj);
}
}    // namespace

void LucyKernelAVX2::forces(const double *x, double *f, const LucyHalfList &list, int jlimit,
                              double hinv, double fcoeff)
{
  list_forces_2d_avx2(x, f, list, jlimit, hinv, fcoeff, fxbuf, fybuf);
}
#endif
