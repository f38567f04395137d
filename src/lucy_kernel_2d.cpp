/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

#include "lucy_kernel_2d.h"

#include "lucy_kernel_2d_avx512.h"
#include "lucy_kernel_2d_generic.h"
#include "lucy_simd.h"

using namespace LAMMPS_NS;

/* ---------------------------------------------------------------------- */

LucyKernel2d *LucyKernel2d::create(LAMMPS *lmp)
{
  switch (LucySIMD::level()) {
#if defined(__x86_64__)
    case LucySIMD::AVX512:
      return new LucyKernel2dAVX512(lmp);
    case LucySIMD::AVX2:
      return new LucyKernel2dAVX2(lmp);
#endif
    default:
      return new LucyKernel2dGeneric(lmp);
  }
}
