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
   it once for each target and dimension (in 2d, z is never read); the
   buffers of s have room for every neighbor of an atom.  EVFLAG (3d): the
   same forces, the same operations in the same order, but w = 0 for the
   pairs with rsq >= cutsq as eval() has them (the force form's w for r = h
   exactly can be a rounding error above zero, with FMA), and the
   tally of the pairs as Pair::ev_tally() makes it: half of a pair's energy
   and virial to atom i, half to neighbor j where j < jlimit (the atoms
   ev_tally() counts, with newton_pair on or off), into the sums of t that
   are not nullptr.  phi = ecoeff (4 - 3 u) w^3 is ecoeff (1 + 3 s) w^3 with
   u = 1 - s: the energy shares u and w with the force (with 4 - 3 w, GCC
   12 does not vectorize the loop; with s = r hinv, the force's 1 - r hinv
   could be rounded differently).
------------------------------------------------------------------------- */

namespace {
struct Scratch {
  double *fx, *fy, *fz;                             // separations, then pair forces
  double *e, *vxx, *vyy, *vzz, *vxy, *vxz, *vyz;    // EVFLAG: pair energies and virials
};

template <int DIM, int EVFLAG>
inline __attribute__((always_inline)) void
list_forces(const double *x, double *f, const LucyHalfList &list, int jlimit, const LucyCoeffs &c,
            const Scratch &s, const LucyTally &t)
{
  double *__restrict fxj = s.fx;
  double *__restrict fyj = s.fy;
  double *__restrict fzj = s.fz;
  double *__restrict ej = s.e;
  double *__restrict vxxj = s.vxx;
  double *__restrict vyyj = s.vyy;
  double *__restrict vzzj = s.vzz;
  double *__restrict vxyj = s.vxy;
  double *__restrict vxzj = s.vxz;
  double *__restrict vyzj = s.vyz;
  const double hinv = c.hinv, fcoeff = c.fcoeff, ecoeff = c.ecoeff, cutsq = c.cutsq;
  // pair sums of the atoms of the list and of the neighbors j < jlimit (EVFLAG)
  double eng = 0.0, vsum[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};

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
      double w = u > 0.0 ? u : 0.0;
      if (EVFLAG) w = rsq < cutsq ? w : 0.0;
      const double fpair = fcoeff * w * w;
      if (EVFLAG) {
        const double delz = fzj[jj];
        ej[jj] = ecoeff * (4.0 - 3.0 * u) * w * w * w;
        vxxj[jj] = delx * delx * fpair;
        vyyj[jj] = dely * dely * fpair;
        vzzj[jj] = delz * delz * fpair;
        vxyj[jj] = delx * dely * fpair;
        vxzj[jj] = delx * delz * fpair;
        vyzj[jj] = dely * delz * fpair;
      }
      fxj[jj] = delx * fpair;
      fyj[jj] = dely * fpair;
      if (DIM == 3) fzj[jj] *= fpair;
    }

    double fx = 0.0, fy = 0.0, fz = 0.0;
    double ei = 0.0, vi[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};    // EVFLAG: atom i's pairs
    for (int jj = 0; jj < jnum; jj++) {
      fx += fxj[jj];
      fy += fyj[jj];
      if (DIM == 3) fz += fzj[jj];
      if (EVFLAG) {
        ei += ej[jj];
        vi[0] += vxxj[jj];
        vi[1] += vyyj[jj];
        vi[2] += vzzj[jj];
        vi[3] += vxyj[jj];
        vi[4] += vxzj[jj];
        vi[5] += vyzj[jj];
      }
      const int j = jlist[jj];
      if (j < jlimit) {
        f[3 * j] -= fxj[jj];
        f[3 * j + 1] -= fyj[jj];
        if (DIM == 3) f[3 * j + 2] -= fzj[jj];
        if (EVFLAG) {
          const double v[6] = {vxxj[jj], vyyj[jj], vzzj[jj], vxyj[jj], vxzj[jj], vyzj[jj]};
          eng += ej[jj];
          for (int k = 0; k < 6; k++) vsum[k] += v[k];
          if (t.eatom) t.eatom[j] += 0.5 * ej[jj];
          if (t.vatom)
            for (int k = 0; k < 6; k++) t.vatom[j][k] += 0.5 * v[k];
        }
      }
    }
    f[3 * i] += fx;
    f[3 * i + 1] += fy;
    if (DIM == 3) f[3 * i + 2] += fz;
    if (EVFLAG) {
      eng += ei;
      for (int k = 0; k < 6; k++) vsum[k] += vi[k];
      if (t.eatom) t.eatom[i] += 0.5 * ei;
      if (t.vatom)
        for (int k = 0; k < 6; k++) t.vatom[i][k] += 0.5 * vi[k];
    }
  }

  if (EVFLAG) {
    if (t.eng) *t.eng += 0.5 * eng;
    if (t.virial)
      for (int k = 0; k < 6; k++) t.virial[k] += 0.5 * vsum[k];
  }
}
}    // namespace

/* ---------------------------------------------------------------------- */

LucyKernelGeneric::LucyKernelGeneric(LAMMPS *lmp) : LucyKernel(lmp), maxpairbuf(0), pairbuf(nullptr)
{
}

/* ---------------------------------------------------------------------- */

LucyKernelGeneric::~LucyKernelGeneric()
{
  memory->destroy(pairbuf);
}

/* ---------------------------------------------------------------------- */

void LucyKernelGeneric::reserve(int maxneigh)
{
  if (maxneigh > maxpairbuf) {
    maxpairbuf = maxneigh;
    memory->grow(pairbuf, NPAIRBUF * maxpairbuf, "pair:pairbuf");
  }
}

/* ---------------------------------------------------------------------- */

double LucyKernelGeneric::memory_usage() const
{
  return (double) NPAIRBUF * maxpairbuf * sizeof(double);
}

/* ----------------------------------------------------------------------
   the buffers of list_forces(), slices of pairbuf
------------------------------------------------------------------------- */

namespace {
Scratch scratch(double *pairbuf, int maxpairbuf)
{
  double *b[LucyKernelGeneric::NPAIRBUF];
  for (int k = 0; k < LucyKernelGeneric::NPAIRBUF; k++) b[k] = pairbuf + (size_t) k * maxpairbuf;
  return {b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9]};
}

constexpr LucyTally NO_TALLY = {nullptr, nullptr, nullptr, nullptr};
}    // namespace

/* ---------------------------------------------------------------------- */

void LucyKernelGeneric::forces(int dimension, const double *x, double *f, const LucyHalfList &list,
                               int jlimit, double hinv, double fcoeff)
{
  const LucyCoeffs c = {hinv, fcoeff, 0.0, 0.0};
  if (dimension == 3)
    list_forces<3, 0>(x, f, list, jlimit, c, scratch(pairbuf, maxpairbuf), NO_TALLY);
  else
    list_forces<2, 0>(x, f, list, jlimit, c, scratch(pairbuf, maxpairbuf), NO_TALLY);
}

/* ---------------------------------------------------------------------- */

void LucyKernelGeneric::forces_ev_3d(const double *x, double *f, const LucyHalfList &list,
                                     int jlimit, const LucyCoeffs &c, const LucyTally &t)
{
  list_forces<3, 1>(x, f, list, jlimit, c, scratch(pairbuf, maxpairbuf), t);
}

/* ---------------------------------------------------------------------- */

#if defined(__x86_64__)

// the target attribute, not -mavx2 -mfma for this file: with those flags, the inline
// functions of the headers included here would be compiled for AVX2 too, and the linker
// may keep such a copy for the callers of the whole plugin, which also run on older CPUs
namespace {
template <int DIM, int EVFLAG>
__attribute__((target("avx2,fma"))) void
list_forces_avx2(const double *x, double *f, const LucyHalfList &list, int jlimit,
                 const LucyCoeffs &c, const Scratch &s, const LucyTally &t)
{
  list_forces<DIM, EVFLAG>(x, f, list, jlimit, c, s, t);
}
}    // namespace

void LucyKernelAVX2::forces(int dimension, const double *x, double *f, const LucyHalfList &list,
                            int jlimit, double hinv, double fcoeff)
{
  const LucyCoeffs c = {hinv, fcoeff, 0.0, 0.0};
  if (dimension == 3)
    list_forces_avx2<3, 0>(x, f, list, jlimit, c, scratch(pairbuf, maxpairbuf), NO_TALLY);
  else
    list_forces_avx2<2, 0>(x, f, list, jlimit, c, scratch(pairbuf, maxpairbuf), NO_TALLY);
}

/* ---------------------------------------------------------------------- */

void LucyKernelAVX2::forces_ev_3d(const double *x, double *f, const LucyHalfList &list, int jlimit,
                                  const LucyCoeffs &c, const LucyTally &t)
{
  list_forces_avx2<3, 1>(x, f, list, jlimit, c, scratch(pairbuf, maxpairbuf), t);
}
#endif
