/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

#include "lucy_kernel.h"

#include "lucy_kernel_avx512.h"
#include "lucy_kernel_generic.h"
#include "lucy_simd.h"

using namespace LAMMPS_NS;

/* ---------------------------------------------------------------------- */

LucyKernel *LucyKernel::create(LAMMPS *lmp)
{
  switch (LucySIMD::level()) {
#if defined(__x86_64__)
    case LucySIMD::AVX512:
      return new LucyKernelAVX512(lmp);
    case LucySIMD::AVX2:
      return new LucyKernelAVX2(lmp);
#endif
    default:
      return new LucyKernelGeneric(lmp);
  }
}
