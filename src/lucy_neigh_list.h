/* -*- c++ -*- ----------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   LucyNeighList: the half neighbor list of "pair_style lucy h neigh own",
   built by the pair style from the owned and ghost atoms whenever LAMMPS
   has reneighbored (exchange, borders, Neighbor::build(), which with no list
   requested only stores the positions for the distance check).

   Which pairs: those of a LAMMPS half list for the same cutoffs (rsq <=
   neighbor->cutneighsq[itype][jtype], the force cutoff plus the skin, rsq
   computed as LAMMPS computes it), each of them once over all processors:
   - newton_pair on: j is taken into i's list if it lies "above" i: higher
     z, or equal z and higher y, or equal z and y and higher x (LAMMPS's
     rule for ghost atoms, npair_half_bin_newton*.cpp), with j > i deciding
     between atoms at the very same position (a ghost there is taken, since
     ghosts come after the owned atoms, as LAMMPS takes it).  Of a pair of
     owned atoms one order is kept; a pair of owned atom A and ghost B' (an
     image of B, owned here or elsewhere) is seen where B is owned as B and
     ghost A', at the opposite separation, so exactly one side keeps it,
     whatever the box shape and the processor grid;
   - newton_pair off, as LAMMPS's newtoff half list: pairs of owned atoms
     once (j > i) and every owned-ghost pair, on both sides (j > i again).
   How: the owned and ghost atoms are sorted into cubic cells over their
   bounding box (a counting sort; x fastest), in Cartesian coordinates, so
   orthogonal and triclinic boxes are the same to it.  A cell's stencil is
   every cell that may hold a j within the cutoff that the rule can take:
   its own row of cells (2d; own layer in 3d) and the rows (layers) above,
   or all around with newton_pair off.  The atoms of the stencil, a few
   contiguous stretches of the sorted coordinates (one per row), are copied
   once per cell into one padded buffer; each owned atom of the cell then
   runs one branch-free loop over it, which tests distance and rule
   together (in the rows above the rule always holds) and writes the
   accepted j without a branch, 8 at a time with AVX-512 compress stores.
------------------------------------------------------------------------- */

#ifndef LMP_LUCY_NEIGH_LIST_H
#define LMP_LUCY_NEIGH_LIST_H

#include <vector>

namespace LAMMPS_NS {

class LucyNeighList {
 public:
  // the list in the layout of LAMMPS's NeighList: ilist[0 .. inum) the owned
  // atoms (in cell order), numneigh[i] and firstneigh[i] per atom index i
  int inum = 0;
  std::vector<int> ilist, numneigh;
  std::vector<int *> firstneigh;
  int maxneigh = 0;            // longest list of one atom
  double npairs = 0.0;         // pairs in the list (last build)
  double ncandidates = 0.0;    // pairs whose distance was tested (last build)
  int built_nlocal = -1, built_nall = -1;
  bool valid = false;

  // false if a coordinate is not finite (nothing built)
  bool build(const double *x, const int *type, int nlocal, int nall, int dimension, int newton,
             int ntypes, double cutmax, double *const *cutneighsq, double binsize_user);
  double memory_usage() const;

 private:
  struct Row {
    int dz, dy, dx;    // a row of cells of the stencil: dx = -dx .. dx at (dy, dz)
    bool mixed;        // newton on: holds atoms below i too (own row in 2d, own layer in 3d)
  };

  std::vector<int> pairs;             // every list, atom after atom
  std::vector<int> offset;            // where atom i's list starts in pairs
  std::vector<double> sx, sy, sz;     // coordinates of the atoms in cell order
  std::vector<int> sidx, stype;       // their atom indices and types
  std::vector<int> cellof;            // the cell of each atom (by atom index)
  std::vector<int> cstart, cursor;    // first sorted slot of each cell (ncell + 1)
  std::vector<Row> stencil;
  // the stencil's atoms of one cell: coordinates, indices, types, padded to 8
  std::vector<double> bx, by, bz;
  std::vector<int> bj, btype;
  double lo[3] = {0.0, 0.0, 0.0};    // lower corner of the cells
  double binsize = 1.0, bininv = 1.0;
  int nb[3] = {1, 1, 1};    // cells along x, y, z

  // cell coordinate of v along d, clamped to the grid (monotonic in v)
  int bin(double v, int d) const
  {
    const double t = (v - lo[d]) * bininv;
    if (!(t > 0.0)) return 0;
    if (t >= nb[d] - 1) return nb[d] - 1;
    return static_cast<int>(t);
  }

  bool bin_atoms(const double *x, const int *type, int nall, int dim, int newton, double cutmax,
                 double binsize_user);
  void make_stencil(int dim, int newton, double reach);
  template <int DIM, int NEWTON, int ONETYPE>
  void build_lists(int nlocal, double cutsq, double *const *cutneighsq);
};

}    // namespace LAMMPS_NS

#endif
