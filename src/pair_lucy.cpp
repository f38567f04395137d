/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   pair_style lucy: Lucy's smoothing kernel as a pair potential.
   Layout follows src/pair_lj_cut.cpp.  Messages are formatted into a
   std::string before they reach Error/utils: the variadic fmt templates
   of the LAMMPS headers must not be instantiated in this plugin (see
   fmt_compat/fmt/format.h).
------------------------------------------------------------------------- */

#include "pair_lucy.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"

#include "lucy_cluster_list.h"
#include "lucy_kernel.h"
#include "lucy_neigh_list.h"
#include "lucy_simd.h"

#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

static constexpr double LUCY_PI = 3.14159265358979323846;

// a number for an error message, as %g (std::to_string prints every digit of 1e300)
static std::string gstr(double value)
{
  char buf[32];
  snprintf(buf, sizeof(buf), "%g", value);
  return buf;
}

/* ---------------------------------------------------------------------- */

PairLucy::PairLucy(LAMMPS *lmp) :
    Pair(lmp), kernel(nullptr), neigh_own(0), neigh_cluster(0), ownlist(nullptr),
    clusterlist(nullptr), half{nullptr, 0, nullptr, nullptr}
{
  writedata = 1;
  kernel = LucyKernel::create(lmp);
  ownlist = new LucyNeighList;
  clusterlist = new LucyClusterList;
}

/* ---------------------------------------------------------------------- */

PairLucy::~PairLucy()
{
  if (copymode) return;

  delete clusterlist;
  delete ownlist;
  delete kernel;

  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);

    memory->destroy(cut);
    memory->destroy(scale);
    memory->destroy(hinv);
    memory->destroy(ecoeff);
    memory->destroy(fcoeff);
  }
}

/* ---------------------------------------------------------------------- */

void PairLucy::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  // neigh cluster: the cluster kernel on every step; on those with energy or virial its ev
  // form, tallied as ev_tally() would (cvatom is never asked for: pair lucy is
  // CENTROID_SAME, so LAMMPS asks for vatom instead)

#if defined(__x86_64__)
  if (cluster_kernel()) {
    use_clusters();
    if (evflag) {
      lucy_cluster_forces_ev_2d_avx2(*clusterlist, hinv[1][1], fcoeff[1][1], ecoeff[1][1],
                                     cutsq[1][1]);
      clusterlist->tally(eflag_global ? &eng_vdwl : nullptr, vflag_global ? virial : nullptr,
                         eflag_atom ? eatom : nullptr, vflag_atom ? vatom : nullptr);
    } else {
      lucy_cluster_forces_2d_avx2(*clusterlist, hinv[1][1], fcoeff[1][1]);
    }
    clusterlist->add_forces(atom->f[0]);
    // evflag is 0 on a step with the pressure alone (newton_pair on): f dot r still
    if (vflag_fdotr) virial_fdotr_compute();
    return;
  }
#endif
  use_list();

  // the Lucy fluid's case, a system of one atom type without special bonds,
  // makes the coefficients loop constants and the neighbor indices plain; in
  // 2d z is irrelevant

  const int onetype = one_type_dim();
  if (evflag) {
    if (force->newton_pair)
      eval_of<1, 1>(onetype);
    else
      eval_of<1, 0>(onetype);
  } else {
    if (force->newton_pair)
      eval_of<0, 1>(onetype);
    else
      eval_of<0, 0>(onetype);
  }

  if (vflag_fdotr) virial_fdotr_compute();
}

/* ----------------------------------------------------------------------
   with s = r/h and w = 1 - s:
     phi     = ecoeff (1 + 3 s) w^3
     -phi'/r = fcoeff w^2,   fcoeff = 12 ecoeff / h^2
   the force needs no division by r, so coincident particles are exact.
   ONETYPE_DIM: 0 the general case (z included, which is 0 in 2d), 2 or 3
   the one-type case of that dimension
------------------------------------------------------------------------- */

template <int EVFLAG, int NEWTON_PAIR, int ONETYPE_DIM> void PairLucy::eval()
{
  constexpr int ONETYPE = ONETYPE_DIM != 0;
  constexpr int DIM = ONETYPE_DIM == 2 ? 2 : 3;
  double evdwl = 0.0;

  // x and f are contiguous 3-vectors: index them flat
  const double *const x = atom->x[0];
  double *const f = atom->f[0];
  const int *const type = atom->type;
  const int nlocal = atom->nlocal;
  const double *const special_lj = force->special_lj;

  // the one-type kernels: the forces, in 3d with the tally of the ev form where asked (cvatom
  // never is: pair lucy is CENTROID_SAME, so LAMMPS asks for vatom instead); without
  // newton_pair the forces on ghost neighbors are not accumulated, nor tallied
  const int jlimit = NEWTON_PAIR ? INT_MAX : nlocal;
  if (ONETYPE && !EVFLAG) {
    kernel->forces(DIM, x, f, half, jlimit, hinv[1][1], fcoeff[1][1]);
    return;
  }
  if (ONETYPE_DIM == 3) {
    kernel->forces_ev_3d(x, f, half, jlimit, {hinv[1][1], fcoeff[1][1], ecoeff[1][1], cutsq[1][1]},
                         {eflag_global ? &eng_vdwl : nullptr, vflag_global ? virial : nullptr,
                          eflag_atom ? eatom : nullptr, vflag_atom ? vatom : nullptr});
    return;
  }

  const int inum = half.inum;
  const int *const ilist = half.ilist;
  const int *const numneigh = half.numneigh;
  int *const *const firstneigh = half.firstneigh;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xtmp = x[3 * i];
    const double ytmp = x[3 * i + 1];
    const double ztmp = x[3 * i + 2];
    const int itype = ONETYPE ? 1 : type[i];
    const int *const jlist = firstneigh[i];
    const int jnum = numneigh[i];

    const double *const cutsqi = cutsq[itype];
    const double *const hinvi = hinv[itype];
    const double *const fcoeffi = fcoeff[itype];
    const double *const ecoeffi = ecoeff[itype];
    double fxtmp = 0.0, fytmp = 0.0, fztmp = 0.0;

    for (int jj = 0; jj < jnum; jj++) {
      int j = jlist[jj];
      double factor_lj = 1.0;
      if (!ONETYPE) {
        factor_lj = special_lj[sbmask(j)];
        j &= NEIGHMASK;
      }
      const int jtype = ONETYPE ? 1 : type[j];

      const double delx = xtmp - x[3 * j];
      const double dely = ytmp - x[3 * j + 1];
      const double delz = (DIM == 3) ? ztmp - x[3 * j + 2] : 0.0;
      const double rsq = delx * delx + dely * dely + delz * delz;

      // branch-free: w = 0 for neighbors in the skin beyond h, whose
      // unpredictable share would otherwise cost branch mispredictions
      // (a select, not fmax(), which GCC calls as a library function)

      const double s = sqrt(rsq) * hinvi[jtype];
      const double u = 1.0 - s;
      const double w = u > 0.0 ? u : 0.0;
      const double fpair = factor_lj * fcoeffi[jtype] * w * w;

      fxtmp += delx * fpair;
      fytmp += dely * fpair;
      if (DIM == 3) fztmp += delz * fpair;
      if (NEWTON_PAIR || j < nlocal) {
        f[3 * j] -= delx * fpair;
        f[3 * j + 1] -= dely * fpair;
        if (DIM == 3) f[3 * j + 2] -= delz * fpair;
      }

      if (EVFLAG && rsq < cutsqi[jtype]) {
        if (eflag_either) evdwl = factor_lj * ecoeffi[jtype] * (1.0 + 3.0 * s) * w * w * w;
        if (DIM == 2)
          tally_2d<NEWTON_PAIR>(i, j, nlocal, evdwl, fpair, delx, dely);
        else
          ev_tally(i, j, nlocal, NEWTON_PAIR, evdwl, 0.0, fpair, delx, dely, delz);
      }
    }
    f[3 * i] += fxtmp;
    f[3 * i + 1] += fytmp;
    if (DIM == 3) f[3 * i + 2] += fztmp;
  }
}

/* ----------------------------------------------------------------------
   eval() for the case one_type_dim() names
------------------------------------------------------------------------- */

template <int EVFLAG, int NEWTON_PAIR> void PairLucy::eval_of(int onetype)
{
  if (onetype == 2)
    eval<EVFLAG, NEWTON_PAIR, 2>();
  else if (onetype == 3)
    eval<EVFLAG, NEWTON_PAIR, 3>();
  else
    eval<EVFLAG, NEWTON_PAIR, 0>();
}

/* ----------------------------------------------------------------------
   the Lucy fluid's case, with its own kernels: one atom type, no bonds;
   its dimension (2 or 3), else 0
------------------------------------------------------------------------- */

int PairLucy::one_type_dim() const
{
  return (atom->ntypes == 1) && (atom->molecular == Atom::ATOMIC) ? domain->dimension : 0;
}

/* ----------------------------------------------------------------------
   the half list of this step: LAMMPS's (neigh lammps) or the own one
   (neigh own), which is rebuilt on the steps LAMMPS has reneighbored on
   (neighbor->ago == 0: Neighbor::build() sets it on every reneighboring,
   at the setup of each run or minimization too), and whenever it does not
   match the atoms (a new run, or a change of the atom counts)
------------------------------------------------------------------------- */

void PairLucy::use_list()
{
  if (!neigh_own) {
    half = {list->ilist, list->inum, list->numneigh, list->firstneigh};
    return;
  }

  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  if (neighbor->ago == 0 || !ownlist->valid || ownlist->built_nlocal != nlocal ||
      ownlist->built_nall != nall) {
    const double binsize = neighbor->binsizeflag ? neighbor->binsize_user : 0.0;
    if (!ownlist->build(atom->x[0], atom->type, nlocal, nall, domain->dimension, force->newton_pair,
                        atom->ntypes, neighbor->cutneighmax, neighbor->cutneighsq, binsize))
      error->one(FLERR,
                 std::string("pair_style lucy neigh own: an atom coordinate is not finite: "
                             "cannot build the neighbor list"));

    // the kernel's scratch holds one atom's neighbors
    kernel->reserve(ownlist->maxneigh);
  }
  half = {ownlist->ilist.data(), ownlist->inum, ownlist->numneigh.data(),
          ownlist->firstneigh.data()};
}

/* ----------------------------------------------------------------------
   whether this system runs the cluster kernel: neigh cluster, the 2d
   one-type case, and a CPU with AVX2 that LUCY_SIMD allows
------------------------------------------------------------------------- */

bool PairLucy::cluster_kernel() const
{
  return neigh_cluster && one_type_dim() == 2 && LucySIMD::level() >= LucySIMD::AVX2;
}

/* ----------------------------------------------------------------------
   the cluster-pair list of this step: built where LAMMPS has reneighbored
   (or where it does not match the atoms), else the positions brought into
   cluster order and the inner list pruned where needed.  Its outer list
   reaches the neighbor cutoff (force cutoff + skin, which LAMMPS keeps
   valid until it reneighbors), its inner list a quarter of the skin beyond
   the force cutoff.
------------------------------------------------------------------------- */

void PairLucy::use_clusters()
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  if (neighbor->ago == 0 || !clusterlist->valid || clusterlist->built_nlocal != nlocal ||
      clusterlist->built_nall != nall) {
    if (!clusterlist->build(atom->x[0], nlocal, nall, force->newton_pair, neighbor->cutneighmax,
                            cut[1][1], 0.25 * neighbor->skin))
      error->one(FLERR,
                 std::string("pair_style lucy neigh cluster: an atom coordinate is not finite: "
                             "cannot build the cluster-pair list"));
  } else {
    clusterlist->update(atom->x[0]);
  }
}

/* ----------------------------------------------------------------------
   what the own list cannot do: stop with an error that says so
------------------------------------------------------------------------- */

void PairLucy::check_own_list()
{
  const std::string use = ": use pair_style lucy h neigh lammps";
  if (force->pair != this)
    error->all(FLERR,
               "pair_style lucy neigh own cannot be a sub-style of pair_style hybrid "
               "(it would list the pairs of all atom types)" +
                   use);
  if (atom->molecular != Atom::ATOMIC)
    error->all(FLERR,
               "pair_style lucy neigh own supports atomic systems only (no bonds, no "
               "special neighbors)" +
                   use);
  if (neighbor->nex_type || neighbor->nex_group || neighbor->nex_mol)
    error->all(FLERR, "pair_style lucy neigh own does not support neigh_modify exclude" + use);
  if (neighbor->includegroup)
    error->all(FLERR, "pair_style lucy neigh own does not support neigh_modify include" + use);
}

/* ----------------------------------------------------------------------
   the half list (LAMMPS's: request it; own: check it can be built), the fast path's
   scratch; say which kernel the one-type case runs
------------------------------------------------------------------------- */

void PairLucy::init_style()
{
  const char *requested = getenv("LUCY_SIMD");
  if (!LucySIMD::known(requested))
    error->all(FLERR,
               std::string("pair_style lucy: environment variable LUCY_SIMD = '") + requested +
                   "' is not one of avx512, avx2, generic");
  if (neigh_own) {
    // no request: LAMMPS still reneighbors (exchange, borders within the ghost cutoff
    // neighbor->cutneighmax) and sets neighbor->ago, and compute() builds the list
    check_own_list();
    ownlist->valid = false;
    clusterlist->valid = false;
  } else {
    Pair::init_style();
  }

  // the kernel's scratch, one slot per neighbor of an atom: no list holds more than
  // neighbor->oneatom (LAMMPS stops with a list overflow error beyond)
  kernel->reserve(neighbor->oneatom);
  if (one_type_dim() && comm->me == 0)
    utils::logmesg(lmp,
                   std::string("pair lucy: ") + std::to_string(one_type_dim()) +
                       "d one-type kernel " + (cluster_kernel() ? "avx2-cluster" : kernel->name()) +
                       "\n");
  if (cluster_kernel() && comm->me == 0)
    utils::logmesg(lmp,
                   std::string("pair lucy: neigh cluster: the pair style builds its "
                               "cluster-pair list, which serves every step, those with "
                               "energy or virial included\n"));
  else if (neigh_own && comm->me == 0)
    utils::logmesg(lmp,
                   std::string("pair lucy: neigh own: the pair style builds its half "
                               "neighbor list\n"));
}

/* ----------------------------------------------------------------------
   Pair::ev_tally() for a 2d pair (delz = 0), inlined: the sampling steps of
   the Lucy fluid (per-atom energy and virial for compute heat/flux) tally
   every pair.  The same sums in the same order as ev_tally().
------------------------------------------------------------------------- */

template <int NEWTON_PAIR>
inline void PairLucy::tally_2d(int i, int j, int nlocal, double evdwl, double fpair, double delx,
                               double dely)
{
  const bool own_i = NEWTON_PAIR || i < nlocal;
  const bool own_j = NEWTON_PAIR || j < nlocal;
  if (eflag_either) {
    if (eflag_global) {
      if (NEWTON_PAIR) {
        eng_vdwl += evdwl;
      } else {
        if (own_i) eng_vdwl += 0.5 * evdwl;
        if (own_j) eng_vdwl += 0.5 * evdwl;
      }
    }
    if (eflag_atom) {
      if (own_i) eatom[i] += 0.5 * evdwl;
      if (own_j) eatom[j] += 0.5 * evdwl;
    }
  }
  if (vflag_either) {
    const double vxx = delx * delx * fpair;
    const double vyy = dely * dely * fpair;
    const double vxy = delx * dely * fpair;
    if (vflag_global) {
      if (NEWTON_PAIR) {
        virial[0] += vxx;
        virial[1] += vyy;
        virial[3] += vxy;
      } else {
        for (const bool own : {own_i, own_j}) {
          if (!own) continue;
          virial[0] += 0.5 * vxx;
          virial[1] += 0.5 * vyy;
          virial[3] += 0.5 * vxy;
        }
      }
    }
    if (vflag_atom) {
      if (own_i) {
        vatom[i][0] += 0.5 * vxx;
        vatom[i][1] += 0.5 * vyy;
        vatom[i][3] += 0.5 * vxy;
      }
      if (own_j) {
        vatom[j][0] += 0.5 * vxx;
        vatom[j][1] += 0.5 * vyy;
        vatom[j][3] += 0.5 * vxy;
      }
    }
  }
}

/* ----------------------------------------------------------------------
   allocate all arrays
------------------------------------------------------------------------- */

void PairLucy::allocate()
{
  allocated = 1;
  int n = atom->ntypes + 1;

  memory->create(setflag, n, n, "pair:setflag");
  for (int i = 1; i < n; i++)
    for (int j = i; j < n; j++) setflag[i][j] = 0;

  memory->create(cutsq, n, n, "pair:cutsq");

  memory->create(cut, n, n, "pair:cut");
  memory->create(scale, n, n, "pair:scale");
  memory->create(hinv, n, n, "pair:hinv");
  memory->create(ecoeff, n, n, "pair:ecoeff");
  memory->create(fcoeff, n, n, "pair:fcoeff");
}

/* ----------------------------------------------------------------------
   global settings: pair_style lucy h
------------------------------------------------------------------------- */

void PairLucy::settings(int narg, char **arg)
{
  const std::string usage = "pair_style lucy h [neigh lammps|own|cluster]";
  if (narg < 1)
    error->all(FLERR,
               "Illegal pair_style lucy command: expected the kernel range h (" + usage +
                   "), got no arguments");

  double h = utils::numeric(FLERR, arg[0], false, lmp);
  if (!std::isfinite(h))
    error->all(FLERR,
               std::string("Illegal pair_style lucy command: kernel range h must be a finite "
                           "number, got ") +
                   arg[0]);
  if (h <= 0.0)
    error->all(FLERR,
               std::string("Illegal pair_style lucy command: kernel range h must be > 0, got ") +
                   arg[0]);

  // keywords; every pair_style command starts from the defaults

  int own = 0, cluster = 0;
  for (int iarg = 1; iarg < narg; iarg += 2) {
    if (strcmp(arg[iarg], "neigh") == 0) {
      if (iarg + 1 >= narg)
        error->all(FLERR,
                   "Illegal pair_style lucy command: keyword neigh needs a value, "
                   "lammps, own or cluster (" +
                       usage + ")");
      if (strcmp(arg[iarg + 1], "own") == 0)
        own = 1, cluster = 0;
      else if (strcmp(arg[iarg + 1], "cluster") == 0)
        own = 1, cluster = 1;
      else if (strcmp(arg[iarg + 1], "lammps") == 0)
        own = 0, cluster = 0;
      else
        error->all(FLERR,
                   std::string("Illegal pair_style lucy command: neigh must be lammps, "
                               "own or cluster, got ") +
                       arg[iarg + 1]);
    } else {
      error->all(FLERR,
                 std::string("Illegal pair_style lucy command: unknown keyword ") + arg[iarg] +
                     " (" + usage + ")");
    }
  }

  cut_global = h;
  neigh_own = own;
  neigh_cluster = cluster;

  // reset the ranges of all pairs set so far to the new global h, as pair lj/cut does

  if (allocated) {
    for (int i = 1; i <= atom->ntypes; i++)
      for (int j = i; j <= atom->ntypes; j++)
        if (setflag[i][j]) cut[i][j] = cut_global;
  }
}

/* ----------------------------------------------------------------------
   set coeffs for one or more type pairs: pair_coeff I J [scale [h_IJ]]
------------------------------------------------------------------------- */

void PairLucy::coeff(int narg, char **arg)
{
  if (narg < 2 || narg > 4)
    error->all(FLERR,
               "Incorrect args for pair coefficients: pair_coeff I J [scale [h]] for pair_style "
               "lucy takes 2 to 4 arguments, got " +
                   std::to_string(narg));
  if (!allocated) allocate();

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);

  double scale_one = 1.0;
  if (narg >= 3) scale_one = utils::numeric(FLERR, arg[2], false, lmp);
  if (!std::isfinite(scale_one))
    error->all(FLERR,
               std::string("Incorrect args for pair coefficients: lucy scale must be a finite "
                           "number, got ") +
                   arg[2]);
  if (scale_one < 0.0)
    error->all(FLERR,
               std::string("Incorrect args for pair coefficients: lucy scale must be >= 0, got ") +
                   arg[2]);

  double cut_one = cut_global;
  if (narg == 4) cut_one = utils::numeric(FLERR, arg[3], false, lmp);
  if (!std::isfinite(cut_one))
    error->all(FLERR,
               std::string("Incorrect args for pair coefficients: lucy range h must be a finite "
                           "number, got ") +
                   arg[3]);
  if (cut_one <= 0.0)
    error->all(FLERR,
               std::string("Incorrect args for pair coefficients: lucy range h must be > 0, got ") +
                   arg[3]);

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      scale[i][j] = scale_one;
      cut[i][j] = cut_one;
      setflag[i][j] = 1;
      count++;
    }
  }

  if (count == 0) error->all(FLERR, std::string("Incorrect args for pair coefficients"));
}

/* ----------------------------------------------------------------------
   init for one type pair i,j and corresponding j,i
------------------------------------------------------------------------- */

double PairLucy::init_one(int i, int j)
{
  if (setflag[i][j] == 0) {
    scale[i][j] = mix_energy(scale[i][i], scale[j][j], cut[i][i], cut[j][j]);
    cut[i][j] = mix_distance(cut[i][i], cut[j][j]);
  }

  const double h = cut[i][j];
  double norm;
  if (domain->dimension == 2)
    norm = 5.0 / (LUCY_PI * h * h);
  else
    norm = 105.0 / (16.0 * LUCY_PI * h * h * h);

  hinv[i][j] = 1.0 / h;
  ecoeff[i][j] = scale[i][j] * norm;
  fcoeff[i][j] = 12.0 * ecoeff[i][j] / (h * h);

  // a tiny h or a huge scale overflows the prefactors: refuse rather than compute inf/NaN

  if (!std::isfinite(hinv[i][j]) || !std::isfinite(fcoeff[i][j]) || !std::isfinite(h * h))
    error->all(FLERR,
               "Pair lucy: coefficients of types " + std::to_string(i) + " " + std::to_string(j) +
                   " overflow (scale " + gstr(scale[i][j]) + ", h " + gstr(h) +
                   "): energy prefactor scale C(h) = " + gstr(ecoeff[i][j]) +
                   ", force prefactor 12 C(h)/h^2 = " + gstr(fcoeff[i][j]));

  // the own list bins nothing, so LAMMPS's binning cannot stop a cutoff far beyond the box
  // ("box size << cutoff", cutoff > 200 bins of one box length) before borders() makes
  // ghost images by the million: the same limit here

  if (neigh_own) {
    const double cutneigh = h + neighbor->skin;
    for (int d = 0; d < domain->dimension; d++)
      if (domain->periodicity[d] && cutneigh > 200.0 * domain->prd[d])
        error->all(FLERR,
                   "pair_style lucy neigh own: cutoff + skin " + gstr(cutneigh) + " of types " +
                       std::to_string(i) + " " + std::to_string(j) +
                       " is more than 200 box lengths (" + gstr(domain->prd[d]) + " along " +
                       "xyz"[d] + "): too many ghost atoms");
  }

  cut[j][i] = cut[i][j];
  scale[j][i] = scale[i][j];
  hinv[j][i] = hinv[i][j];
  ecoeff[j][i] = ecoeff[i][j];
  fcoeff[j][i] = fcoeff[i][j];

  return cut[i][j];
}

/* ----------------------------------------------------------------------
   proc 0 writes to restart file
------------------------------------------------------------------------- */

void PairLucy::write_restart(FILE *fp)
{
  write_restart_settings(fp);

  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (setflag[i][j]) {
        fwrite(&scale[i][j], sizeof(double), 1, fp);
        fwrite(&cut[i][j], sizeof(double), 1, fp);
      }
    }
}

/* ----------------------------------------------------------------------
   proc 0 reads from restart file, bcasts
------------------------------------------------------------------------- */

void PairLucy::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();

  int me = comm->me;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
      if (setflag[i][j]) {
        if (me == 0) {
          utils::sfread(FLERR, &scale[i][j], sizeof(double), 1, fp, nullptr, error);
          utils::sfread(FLERR, &cut[i][j], sizeof(double), 1, fp, nullptr, error);
        }
        MPI_Bcast(&scale[i][j], 1, MPI_DOUBLE, 0, world);
        MPI_Bcast(&cut[i][j], 1, MPI_DOUBLE, 0, world);
      }
    }
}

/* ---------------------------------------------------------------------- */

void PairLucy::write_restart_settings(FILE *fp)
{
  fwrite(&cut_global, sizeof(double), 1, fp);
  fwrite(&mix_flag, sizeof(int), 1, fp);
}

/* ---------------------------------------------------------------------- */

void PairLucy::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) {
    utils::sfread(FLERR, &cut_global, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &mix_flag, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(&cut_global, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&mix_flag, 1, MPI_INT, 0, world);
}

/* ----------------------------------------------------------------------
   proc 0 writes to data file; %.17g so that a data file round-trips exactly
------------------------------------------------------------------------- */

void PairLucy::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->ntypes; i++)
    fprintf(fp, "%d %.17g %.17g\n", i, scale[i][i], cut[i][i]);
}

/* ---------------------------------------------------------------------- */

void PairLucy::write_data_all(FILE *fp)
{
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++)
      fprintf(fp, "%d %d %.17g %.17g\n", i, j, scale[i][j], cut[i][j]);
}

/* ---------------------------------------------------------------------- */

double PairLucy::single(int /*i*/, int /*j*/, int itype, int jtype, double rsq,
                        double /*factor_coul*/, double factor_lj, double &fforce)
{
  const double s = sqrt(rsq) * hinv[itype][jtype];
  const double w = 1.0 - s;
  fforce = factor_lj * fcoeff[itype][jtype] * w * w;
  return factor_lj * ecoeff[itype][jtype] * (1.0 + 3.0 * s) * w * w * w;
}

/* ----------------------------------------------------------------------
   "scale" is exposed so that fix adapt can ramp the kernel's strength
------------------------------------------------------------------------- */

void *PairLucy::extract(const char *str, int &dim)
{
  dim = 2;
  if (strcmp(str, "scale") == 0) return (void *) scale;
  return nullptr;
}

/* ----------------------------------------------------------------------
   per-atom energy and virial (Pair's), the kernels' scratch, the own list
------------------------------------------------------------------------- */

double PairLucy::memory_usage()
{
  double bytes = Pair::memory_usage();
  bytes += kernel->memory_usage();
  if (ownlist) bytes += ownlist->memory_usage();
  if (clusterlist) bytes += clusterlist->memory_usage();
  return bytes;
}
