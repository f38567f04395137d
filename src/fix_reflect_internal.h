/* -*- c++ -*- ----------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   fix reflect/internal: elastic walls that confine the atoms of a group
   to a slab inside the box, while pair forces act across the walls.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(reflect/internal,FixReflectInternal);
// clang-format on
#else

#ifndef LMP_FIX_REFLECT_INTERNAL_H
#define LMP_FIX_REFLECT_INTERNAL_H

#include "fix.h"

namespace LAMMPS_NS {

class FixReflectInternal : public Fix {
 public:
  FixReflectInternal(class LAMMPS *, int, char **);

  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_integrate() override;
  double compute_scalar() override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 protected:
  int nslab;          // number of confined dimensions
  int slabdim[3];     // dimension of each slab: 0,1,2 = x,y,z
  double lo[3];       // lower wall of each slab, box units
  double hi[3];       // upper wall of each slab, box units
  bigint nreflect;    // reflections done by this proc since the fix was defined

  bigint count_outside();
  [[noreturn]] void step_too_long(int, int);
  double offset_from_center(int, double) const;
};

}    // namespace LAMMPS_NS

#endif
#endif
