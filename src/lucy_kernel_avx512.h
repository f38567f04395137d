/* -*- c++ -*- ----------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   the avx512 form of LucyKernel (2d and 3d): one fused pass, 8 neighbors at a time
   with gathers and scatters (a neighbor list holds each j once, so the 8
   scattered lanes never collide), two atoms i at a time: their two
   independent chains hide the latency of the square root; their scatters
   run one after the other, so a neighbor the two share is updated twice,
   not once.  Its forces need no scratch; its ev form (3d) is the avx2 one,
   inherited with its scratch.
------------------------------------------------------------------------- */

#ifndef LMP_LUCY_KERNEL_AVX512_H
#define LMP_LUCY_KERNEL_AVX512_H

#if defined(__x86_64__)

#include "lucy_kernel_generic.h"

namespace LAMMPS_NS {

class LucyKernelAVX512 : public LucyKernelAVX2 {
 public:
  LucyKernelAVX512(class LAMMPS *lmp) : LucyKernelAVX2(lmp) {}

  const char *name() const override { return "avx512"; }
  void forces(int, const double *, double *, const LucyHalfList &, int, double, double) override;
};

}    // namespace LAMMPS_NS

#endif
#endif
