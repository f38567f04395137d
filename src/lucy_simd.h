/* -*- c++ -*- ----------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   LucySIMD: which instruction set the SIMD forms of pair_style lucy (its
   one-type kernels, LucyKernel, and the scans of its own neighbor
   list, LucyNeighList) use.  One build of the plugin runs on every x86
   CPU, so the choice is made at run time, from what the CPU has and what
   the environment variable LUCY_SIMD allows.
------------------------------------------------------------------------- */

#ifndef LMP_LUCY_SIMD_H
#define LMP_LUCY_SIMD_H

namespace LAMMPS_NS {
namespace LucySIMD {

  // slowest first: a level the CPU cannot run falls back to the next lower one
  enum Level { GENERIC, AVX2, AVX512 };

  // the fastest level the CPU runs, or the one LUCY_SIMD (avx512, avx2 or generic) caps it
  // to; chosen once, when the plugin is loaded
  Level level();

  // the level's name, as LUCY_SIMD spells it and the log prints it
  const char *name(Level);

  // whether a value of LUCY_SIMD names a level (an unset variable is nullptr, which does)
  bool known(const char *requested);

}    // namespace LucySIMD
}    // namespace LAMMPS_NS

#endif
