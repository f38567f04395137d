/* -*- c++ -*- ----------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   the generic and the avx2 forms of LucyKernel: one source, compiled
   for any CPU and for AVX2+FMA, in 2d and 3d, and the ev form in 3d.  Per
   atom, the separations are gathered into buffers, the arithmetic (sqrt
   included, and the ev form's pair energies and virials) runs on contiguous
   arrays, which GCC vectorizes, and the forces (and tallies) are scattered
   in a last loop.
------------------------------------------------------------------------- */

#ifndef LMP_LUCY_KERNEL_GENERIC_H
#define LMP_LUCY_KERNEL_GENERIC_H

#include "lucy_kernel.h"

namespace LAMMPS_NS {

class LucyKernelGeneric : public LucyKernel {
 public:
  LucyKernelGeneric(class LAMMPS *);
  ~LucyKernelGeneric() override;

  const char *name() const override { return "generic"; }
  void reserve(int) override;
  double memory_usage() const override;
  void forces(int, const double *, double *, const LucyHalfList &, int, double, double) override;
  void forces_ev_3d(const double *, double *, const LucyHalfList &, int, const LucyCoeffs &,
                    const LucyTally &) override;

  // per-neighbor buffers of one atom: separations and pair forces (x, y, z), and for the ev
  // form the pair energies and virials (6)
  static constexpr int NPAIRBUF = 10;

 protected:
  int maxpairbuf;     // length of each per-neighbor buffer
  double *pairbuf;    // the NPAIRBUF buffers, one after the other
};

#if defined(__x86_64__)
class LucyKernelAVX2 : public LucyKernelGeneric {
 public:
  LucyKernelAVX2(class LAMMPS *lmp) : LucyKernelGeneric(lmp) {}

  const char *name() const override { return "avx2"; }
  void forces(int, const double *, double *, const LucyHalfList &, int, double, double) override;
  void forces_ev_3d(const double *, double *, const LucyHalfList &, int, const LucyCoeffs &,
                    const LucyTally &) override;
};
#endif

}    // namespace LAMMPS_NS

#endif
