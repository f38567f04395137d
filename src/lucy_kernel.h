/* -*- c++ -*- ----------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   LucyKernel: the forces of pair_style lucy in the Lucy fluid's case (one
   atom type, no bonds; 2d or 3d) on the steps that need no energy or
   virial, and in 3d their ev form for the steps that do, the accelerated
   variant of PairLucy::eval() as the OPT package keeps its variants beside
   the plain style.  It comes in one class per instruction set
   (lucy_kernel_generic.h: generic and avx2, lucy_kernel_avx512.h: avx512),
   each a template of its loop on the dimension; create() makes the one
   LucySIMD chose.  All of them give the forces, energies and virials of
   the general path to round-off.
------------------------------------------------------------------------- */

#ifndef LMP_LUCY_KERNEL_H
#define LMP_LUCY_KERNEL_H

#include "pointers.h"

namespace LAMMPS_NS {

// a half neighbor list in the layout of NeighList: LAMMPS's or LucyNeighList's
struct LucyHalfList {
  const int *ilist;
  int inum;
  const int *numneigh;
  int *const *firstneigh;
};

// the coefficients of the one type pair: 1/h, the force and energy prefactors, h^2
struct LucyCoeffs {
  double hinv, fcoeff, ecoeff, cutsq;
};

// where the ev form adds what Pair::ev_tally() would: eng_vdwl, virial (xx, yy, zz, xy, xz,
// yz), eatom, vatom; a nullptr is a sum not asked for
struct LucyTally {
  double *eng;
  double *virial;
  double *eatom;
  double **vatom;
};

class LucyKernel : protected Pointers {
 public:
  LucyKernel(class LAMMPS *lmp) : Pointers(lmp) {}
  ~LucyKernel() override = default;

  // the kernel of the instruction set LucySIMD::level() names
  static LucyKernel *create(class LAMMPS *);

  // the name the log prints: "pair lucy: 2d one-type kernel <name>" (3d likewise)
  virtual const char *name() const = 0;

  // room for the scratch of atoms with up to maxneigh neighbors
  virtual void reserve(int /*maxneigh*/) {}
  virtual double memory_usage() const { return 0.0; }

  // adds to f the pair forces of every pair of the list, with -phi'(r)/r =
  // fcoeff (1 - r hinv)^2 for r < 1/hinv: the full force to atom i, the
  // opposite to neighbor j where j < jlimit (INT_MAX with newton_pair, the
  // owned atoms without); x and f are contiguous 3-vectors, of which
  // dimension (2 or 3) components count
  virtual void forces(int dimension, const double *x, double *f, const LucyHalfList &list,
                      int jlimit, double hinv, double fcoeff) = 0;

  // the ev form in 3d: the same forces to the bit but none for r^2 >= cutsq (where the
  // force form's (1 - r hinv)^2 may be a rounding error above 0), and the tally of the pairs
  // with phi = ecoeff (1 + 3 r hinv) (1 - r hinv)^3 as Pair::ev_tally() makes it: half of a
  // pair's energy and virial to atom i, half to neighbor j where j < jlimit (all with
  // newton_pair, the owned atoms without)
  virtual void forces_ev_3d(const double *x, double *f, const LucyHalfList &list, int jlimit,
                            const LucyCoeffs &coeffs, const LucyTally &tally) = 0;
};

}    // namespace LAMMPS_NS

#endif
