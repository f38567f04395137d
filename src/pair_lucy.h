/* -*- c++ -*- ----------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   Lucy's smoothing kernel used as a pair potential (the "Lucy fluid"):
     phi(r) = scale * C_d(h) * (1 + 3 r/h) (1 - r/h)^3   for r < h
   with C_2 = 5/(pi h^2) and C_3 = 105/(16 pi h^3), the normalisation of
   the kernel to unit integral in 2d and 3d.

   pair_style lucy h [neigh lammps|own|cluster]: with "neigh own" the style
   requests no neighbor list from LAMMPS and builds its own half list
   (LucyNeighList, lucy_neigh_list.h) whenever LAMMPS reneighbors.  The
   one-type case (2d or 3d) runs a SIMD kernel (LucyKernel, lucy_kernel.h)
   on the steps that need no energy or virial, and in 3d its ev form on
   those that do.  "neigh cluster" is "neigh
   own" whose 2d one-type case, where the CPU has AVX2, runs instead a
   cluster-pair list and kernel (LucyClusterList, lucy_cluster_list.h) on
   every step, energy and virial included.
------------------------------------------------------------------------- */

#ifdef PAIR_CLASS
// clang-format off
PairStyle(lucy,PairLucy);
// clang-format on
#else

#ifndef LMP_PAIR_LUCY_H
#define LMP_PAIR_LUCY_H

#include "lucy_kernel.h"
#include "pair.h"

namespace LAMMPS_NS {

class PairLucy : public Pair {
 public:
  PairLucy(class LAMMPS *);
  ~PairLucy() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  void write_data(FILE *) override;
  void write_data_all(FILE *) override;
  double single(int, int, int, int, double, double, double, double &) override;
  void *extract(const char *, int &) override;
  double memory_usage() override;

 protected:
  double cut_global;    // global kernel range h
  double **cut;         // kernel range h_IJ
  double **scale;       // dimensionless energy scale of pair IJ
  double **hinv;        // 1/h_IJ
  double **ecoeff;      // scale * C_d(h_IJ): energy prefactor
  double **fcoeff;      // 12 ecoeff / h_IJ^2: force prefactor of (1 - r/h)^2

  LucyKernel *kernel;    // the one-type case: forces (2d, 3d), forces with energy and virial (3d)

  int neigh_own;                   // 1: own half list ("neigh own"), 0: LAMMPS's ("neigh lammps")
  int neigh_cluster;               // 1: "neigh cluster" (neigh_own is 1 too)
  class LucyNeighList *ownlist;    // the own list, built in compute() after each reneighboring
  class LucyClusterList *clusterlist;    // the cluster-pair list of neigh cluster

  LucyHalfList half;    // the half list compute() works on this step: LAMMPS's or the own one

  void check_own_list();
  void use_list();
  bool cluster_kernel() const;
  void use_clusters();

  virtual void allocate();
  int one_type_dim() const;
  template <int EVFLAG, int NEWTON_PAIR, int ONETYPE_DIM> void eval();
  template <int EVFLAG, int NEWTON_PAIR> void eval_of(int);
  template <int NEWTON_PAIR> void tally_2d(int, int, int, double, double, double, double);
};

}    // namespace LAMMPS_NS

#endif
#endif
