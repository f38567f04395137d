/* -*- c++ -*- ----------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal, compute fourier/modes), built against the
   29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   compute fourier/modes: the lowest Fourier modes of the density and of
   the longitudinal and transverse currents of a group, for the wave
   vectors of a periodic orthogonal box, as a global vector.
------------------------------------------------------------------------- */

#ifdef COMPUTE_CLASS
// clang-format off
ComputeStyle(fourier/modes,ComputeFourierModes);
// clang-format on
#else

#ifndef LMP_COMPUTE_FOURIER_MODES_H
#define LMP_COMPUTE_FOURIER_MODES_H

#include "compute.h"

#include <vector>

namespace LAMMPS_NS {

class ComputeFourierModes : public Compute {
 public:
  ComputeFourierModes(class LAMMPS *, int, char **);
  ~ComputeFourierModes() override;

  void init() override;
  void compute_vector() override;
  double memory_usage() override;

 protected:
  int nmax;                 // largest |n| of the wave vectors k = 2 pi (nx/Lx, ny/Ly[, nz/Lz])
  int nk;                   // number of wave vectors (one of each +-k pair)
  int nvalues;              // values per wave vector: 6 in 2d (rho, j_L, j_T), 4 in 3d (rho, j_L)
  std::vector<int> nvec;    // 3 integers (nx, ny, nz) per wave vector, in output order
  std::vector<double> local;    // this proc's values, nk * nvalues
  std::vector<double> sums;     // this proc's sums A_0, A_d (d < dim) per wave vector, Re and Im
  std::vector<double> table;    // per chunk of atoms: v_d, cos and sin of m theta_d, m = 0..nmax

  void check_box();
};

}    // namespace LAMMPS_NS

#endif
#endif
