/* -*- c++ -*- ----------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   LucyClusterList: the cluster-pair list of "pair_style lucy h neigh
   cluster" in the Lucy fluid's case (2d, one atom type), in the scheme of
   GROMACS's nbnxm (Pall and Hess, Comput. Phys. Commun. 184, 2641 (2013)):
   - when LAMMPS has reneighbored, the owned and ghost atoms are sorted into
     columns along x (1.4 times as wide as a square of 4 atoms), by y within
     a column (a counting sort over cells of about one atom), and cut into
     clusters of 4 consecutive atoms (the last one of a column padded);
   - the outer list holds every pair of clusters I <= J whose bounding boxes
     are within the neighbor cutoff (force cutoff + skin) of each other,
     each with a 16-bit mask of the atom pairs that count, in the order the
     kernel visits them (bit 4 r + k: atom k of I with atom k ^ r of J):
     every pair of two owned atoms once; an owned atom with a ghost always
     with newton_pair off, and with it on only where the ghost lies "above"
     the owned atom by the rule of LucyNeighList (so exactly one processor
     computes it); never two ghosts, a padding slot or an atom with itself;
   - dynamic pruning: the inner list, which the kernel runs, holds the pairs
     of the outer list whose bounding boxes are within the force cutoff +
     rprune; it is pruned again (from the outer list, at the current
     positions) on the first step on which an atom, owned or ghost, has
     moved more than rprune / 2 since the last pruning, so every atom pair
     within the force cutoff is in it on every step.  LAMMPS's skin keeps
     the outer list complete until it reneighbors, as for its own lists.
   The kernel (lucy_kernel_cluster.cpp) computes an i-cluster against a
   j-cluster in SIMD registers from the clusters' coordinates, which are
   copied into cluster order on each step, and accumulates the forces in
   cluster order; add_forces() adds them to LAMMPS's f.  On the steps with
   energy or virial its ev form also sums each atom's pair energies and
   virials in cluster order, which tally() hands to LAMMPS as ev_tally()
   would.
------------------------------------------------------------------------- */

#ifndef LMP_LUCY_CLUSTER_LIST_H
#define LMP_LUCY_CLUSTER_LIST_H

#include <cstdint>
#include <vector>

namespace LAMMPS_NS {

class LucyClusterList {
 public:
  static constexpr int CLUSTER = 4;    // atoms per cluster

  // per cluster c: xy[8 c .. 8 c + 3] the x of its atoms, xy[8 c + 4 .. 8 c + 7] their y;
  // fxy the forces on them, the same layout
  std::vector<double> xy, fxy;
  int nclusters = 0;

  // the ev kernel's sums over the pairs of each atom, the layout of xy: eng_vxy[8 c + k] the
  // energies phi, eng_vxy[8 c + 4 + k] delx dely fpair; vxx_vyy delx^2 fpair and dely^2 fpair
  // (whole pairs: tally() gives each atom half, as ev_tally() does)
  std::vector<double> eng_vxy, vxx_vyy;

  // the inner list: i-cluster ci[n] against j-clusters jc[start[n] .. start[n + 1]), whose
  // masks are mask[...]
  std::vector<int> ci, start, jc;
  std::vector<uint16_t> mask;

  int built_nlocal = -1, built_nall = -1;
  bool valid = false;

  // at a reneighboring: clusters, outer list and a first pruning; false if a coordinate is
  // not finite (nothing built)
  bool build(const double *x, int nlocal, int nall, int newton, double cutneigh, double cutforce,
             double rprune);
  // on the other steps: the positions into cluster order, and a pruning where needed
  void update(const double *x);
  // f += the cluster forces, to the owned atoms (and the ghosts with newton_pair)
  void add_forces(double *f) const;
  // after the ev kernel, ev_tally()'s sums for the same atoms: half of each pair's energy and
  // virial to each of its atoms, into eng and virial (xx, yy, xy) and per atom into eatom and
  // vatom; a nullptr is a sum not asked for
  void tally(double *eng, double *virial, double *eatom, double **vatom) const;
  double memory_usage() const;

 private:
  std::vector<int> slot_atom;          // atom index of each slot (padding: the cluster's first)
  std::vector<uint8_t> valid_slots;    // per cluster: bit k set if slot k holds an atom
  std::vector<uint8_t> owned_slots;    // per cluster: bit k set if slot k holds an owned atom
  std::vector<int> place;              // per atom: where its x lies in xy (its y 4 further)
  int nback = 0;                       // add_forces() adds to atoms 0 .. nback - 1
  std::vector<double> xy_pruned;       // the positions of the last pruning
  std::vector<double> box;             // per cluster: xlo, xhi, ylo, yhi
  // outer list: j-clusters of cluster i, outer_j[outer_start[i] .. outer_start[i + 1]), and
  // their masks (the vectors are longer than the list)
  std::vector<int> outer_start, outer_j;
  std::vector<uint16_t> outer_mask;
  std::vector<int> col_start;              // first cluster of each column (ncol + 1)
  std::vector<double> col_xlo, col_xhi;    // per column: its clusters' x range
  std::vector<int> col_first;              // build scratch: a column's first candidate
  std::vector<uint32_t> j_slots;           // build scratch: slot masks in the j-cluster order
  std::vector<int> order, cell_end, atom_cell;    // sort scratch
  double cutforce_ = 0.0, rprune_ = 0.0;

  void positions(const double *x);
  void bounding_boxes();
  void prune();
};

#if defined(__x86_64__)
// the cluster kernel, AVX2 and FMA (4 x 4 atom pairs per cluster pair): fxy = the forces of
// the inner list's pairs, -phi'(r)/r = fcoeff (1 - r hinv)^2 for r < 1/hinv
void lucy_cluster_forces_2d_avx2(LucyClusterList &, double hinv, double fcoeff);
// the same forces, to the bit, and the sums eng_vxy and vxx_vyy of the pairs within the
// cutoff (r^2 < cutsq, as eval() tallies), phi = ecoeff (1 + 3 r hinv) (1 - r hinv)^3
void lucy_cluster_forces_ev_2d_avx2(LucyClusterList &, double hinv, double fcoeff, double ecoeff,
                                    double cutsq);
#endif

}    // namespace LAMMPS_NS

#endif
