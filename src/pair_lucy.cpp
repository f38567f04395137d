/* ----------------------------------------------------------------------
   lucy-kappa: LUCY plugin for LAMMPS (29 Sep 2021 API)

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

#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

static constexpr double LUCY_PI = 3.14159265358979323846;

/* ---------------------------------------------------------------------- */

PairLucy::PairLucy(LAMMPS *lmp) : Pair(lmp)
{
  writedata = 1;
}

/* ---------------------------------------------------------------------- */

PairLucy::~PairLucy()
{
  if (copymode) return;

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

/* ----------------------------------------------------------------------
   with s = r/h and w = 1 - s:
     phi     = ecoeff (1 + 3 s) w^3
     -phi'/r = fcoeff w^2,   fcoeff = 12 ecoeff / h^2
   the force needs no division by r, so coincident particles are exact
------------------------------------------------------------------------- */

void PairLucy::compute(int eflag, int vflag)
{
  int i, j, ii, jj, inum, jnum, itype, jtype;
  double xtmp, ytmp, ztmp, delx, dely, delz, evdwl, fpair;
  double rsq, s, w, factor_lj;
  int *ilist, *jlist, *numneigh, **firstneigh;

  evdwl = 0.0;
  ev_init(eflag, vflag);

  double **x = atom->x;
  double **f = atom->f;
  int *type = atom->type;
  int nlocal = atom->nlocal;
  double *special_lj = force->special_lj;
  int newton_pair = force->newton_pair;

  inum = list->inum;
  ilist = list->ilist;
  numneigh = list->numneigh;
  firstneigh = list->firstneigh;

  for (ii = 0; ii < inum; ii++) {
    i = ilist[ii];
    xtmp = x[i][0];
    ytmp = x[i][1];
    ztmp = x[i][2];
    itype = type[i];
    jlist = firstneigh[i];
    jnum = numneigh[i];

    const double *cutsqi = cutsq[itype];
    const double *hinvi = hinv[itype];
    const double *fcoeffi = fcoeff[itype];
    const double *ecoeffi = ecoeff[itype];
    double fxtmp = 0.0, fytmp = 0.0, fztmp = 0.0;

    for (jj = 0; jj < jnum; jj++) {
      j = jlist[jj];
      factor_lj = special_lj[sbmask(j)];
      j &= NEIGHMASK;

      delx = xtmp - x[j][0];
      dely = ytmp - x[j][1];
      delz = ztmp - x[j][2];
      rsq = delx * delx + dely * dely + delz * delz;
      jtype = type[j];

      if (rsq < cutsqi[jtype]) {
        s = sqrt(rsq) * hinvi[jtype];
        w = 1.0 - s;
        fpair = factor_lj * fcoeffi[jtype] * w * w;

        fxtmp += delx * fpair;
        fytmp += dely * fpair;
        fztmp += delz * fpair;
        if (newton_pair || j < nlocal) {
          f[j][0] -= delx * fpair;
          f[j][1] -= dely * fpair;
          f[j][2] -= delz * fpair;
        }

        if (eflag) evdwl = factor_lj * ecoeffi[jtype] * (1.0 + 3.0 * s) * w * w * w;

        if (evflag) ev_tally(i, j, nlocal, newton_pair, evdwl, 0.0, fpair, delx, dely, delz);
      }
    }
    f[i][0] += fxtmp;
    f[i][1] += fytmp;
    f[i][2] += fztmp;
  }

  if (vflag_fdotr) virial_fdotr_compute();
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
  if (narg != 1)
    error->all(FLERR,
               "Illegal pair_style lucy command: expected 1 argument (the kernel range h), got " +
                   std::to_string(narg));

  double h = utils::numeric(FLERR, arg[0], false, lmp);
  if (!std::isfinite(h) || h <= 0.0)
    error->all(FLERR,
               std::string("Illegal pair_style lucy command: kernel range h must be > 0, got ") +
                   arg[0]);
  cut_global = h;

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
  if (!std::isfinite(scale_one) || scale_one < 0.0)
    error->all(FLERR,
               std::string("Incorrect args for pair coefficients: lucy scale must be >= 0, got ") +
                   arg[2]);

  double cut_one = cut_global;
  if (narg == 4) cut_one = utils::numeric(FLERR, arg[3], false, lmp);
  if (!std::isfinite(cut_one) || cut_one <= 0.0)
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
  for (int i = 1; i <= atom->ntypes; i++) fprintf(fp, "%d %.17g %.17g\n", i, scale[i][i], cut[i][i]);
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
