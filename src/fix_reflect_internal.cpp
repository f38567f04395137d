/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   fix reflect/internal: the reflection of fix wall/reflect (position
   mirrored, normal velocity reversed, in post_integrate), applied to a slab
   inside the box.  The slab may touch or straddle a periodic boundary:
   coordinates are measured from the slab centre by the minimum image, so
   the unwrapped positions that atoms have between reneighborings work too.
------------------------------------------------------------------------- */

#include "fix_reflect_internal.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "group.h"
#include "lattice.h"
#include "update.h"

#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

static const char *const DIMNAME[3] = {"x", "y", "z"};

/* ---------------------------------------------------------------------- */

FixReflectInternal::FixReflectInternal(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), nslab(0), nreflect(0)
{
  const std::string usage =
      "Illegal fix reflect/internal command: usage is fix ID group reflect/internal "
      "dim lo hi [dim lo hi ...] [units lattice|box]";
  if (narg < 6) error->all(FLERR, usage);

  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
  restart_global = 1;

  int scaleflag = 1;
  int iarg = 3;
  while (iarg < narg) {
    int dim = -1;
    for (int d = 0; d < 3; d++)
      if (strcmp(arg[iarg], DIMNAME[d]) == 0) dim = d;

    if (dim >= 0) {
      if (iarg + 3 > narg)
        error->all(FLERR, usage + " (dimension " + arg[iarg] + " needs both lo and hi)");
      for (int m = 0; m < nslab; m++)
        if (slabdim[m] == dim)
          error->all(FLERR,
                     std::string("Fix reflect/internal: dimension ") + DIMNAME[dim] +
                         " is given twice");
      if (dim == 2 && domain->dimension == 2)
        error->all(FLERR, std::string("Fix reflect/internal: cannot confine z in a 2d simulation"));
      slabdim[nslab] = dim;
      lo[nslab] = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      hi[nslab] = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      if (!std::isfinite(lo[nslab]) || !std::isfinite(hi[nslab]))
        error->all(FLERR,
                   std::string("Fix reflect/internal: ") + DIMNAME[dim] +
                       " slab walls must be finite numbers, got " + arg[iarg + 1] + " " +
                       arg[iarg + 2]);
      if (lo[nslab] >= hi[nslab])
        error->all(FLERR,
                   std::string("Fix reflect/internal: ") + DIMNAME[dim] +
                       " slab needs lo < hi, got " + arg[iarg + 1] + " " + arg[iarg + 2]);
      nslab++;
      iarg += 3;
    } else if (strcmp(arg[iarg], "units") == 0) {
      if (iarg + 2 > narg) error->all(FLERR, usage);
      if (strcmp(arg[iarg + 1], "box") == 0)
        scaleflag = 0;
      else if (strcmp(arg[iarg + 1], "lattice") == 0)
        scaleflag = 1;
      else
        error->all(FLERR,
                   std::string("Fix reflect/internal: units must be lattice or box, got ") +
                       arg[iarg + 1]);
      iarg += 2;
    } else
      error->all(FLERR,
                 std::string("Fix reflect/internal: unknown keyword or dimension ") + arg[iarg] +
                     " (expected x, y, z or units)");
  }

  if (nslab == 0) error->all(FLERR, usage);

  if (scaleflag) {
    const double latscale[3] = {domain->lattice->xlattice, domain->lattice->ylattice,
                                domain->lattice->zlattice};
    for (int m = 0; m < nslab; m++) {
      lo[m] *= latscale[slabdim[m]];
      hi[m] *= latscale[slabdim[m]];
    }
  }
}

/* ---------------------------------------------------------------------- */

int FixReflectInternal::setmask()
{
  int mask = 0;
  mask |= POST_INTEGRATE;
  return mask;
}

/* ----------------------------------------------------------------------
   the box can change between definition and run, so check the slabs here
------------------------------------------------------------------------- */

void FixReflectInternal::init()
{
  if (domain->triclinic)
    error->all(FLERR, std::string("Fix reflect/internal does not support triclinic boxes"));

  const int periodic[3] = {domain->xperiodic, domain->yperiodic, domain->zperiodic};
  for (int m = 0; m < nslab; m++) {
    const int d = slabdim[m];
    const std::string slab = std::string(DIMNAME[d]) + " slab [" + std::to_string(lo[m]) + ", " +
        std::to_string(hi[m]) + "]";
    if (periodic[d]) {
      if (hi[m] - lo[m] >= domain->prd[d])
        error->all(FLERR,
                   "Fix reflect/internal: " + slab +
                       " is not narrower than the periodic box length " +
                       std::to_string(domain->prd[d]));
    } else if (lo[m] < domain->boxlo[d] || hi[m] > domain->boxhi[d]) {
      error->all(FLERR, "Fix reflect/internal: " + slab + " lies outside the non-periodic box");
    }
  }
}

/* ----------------------------------------------------------------------
   atoms of the group must start inside their slab
------------------------------------------------------------------------- */

void FixReflectInternal::setup(int /*vflag*/)
{
  bigint nlocal_outside = count_outside();
  bigint noutside;
  MPI_Allreduce(&nlocal_outside, &noutside, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (noutside > 0)
    error->all(FLERR,
               "Fix reflect/internal " + std::string(id) + ": " + std::to_string(noutside) +
                   " atom(s) of group " + group->names[igroup] +
                   " are outside their slab at setup");
}

/* ---------------------------------------------------------------------- */

void FixReflectInternal::post_integrate()
{
  double **x = atom->x;
  double **v = atom->v;
  int *mask = atom->mask;
  int nlocal = atom->nlocal;
  const double dt = update->dt;

  for (int m = 0; m < nslab; m++) {
    const int d = slabdim[m];
    const double half = 0.5 * (hi[m] - lo[m]);
    const double center = 0.5 * (lo[m] + hi[m]);

    for (int i = 0; i < nlocal; i++) {
      if (!(mask[i] & groupbit)) continue;

      // the step just taken was v dt (velocity Verlet: x += dt v after the half kick); a
      // step longer than the slab cannot be undone by one mirror image, and one of nearly
      // a whole periodic box length would look, in the minimum image, like a short move

      if (!(fabs(v[i][d]) * dt <= 2.0 * half)) step_too_long(i, d);    // NaN too

      // nearly every atom is inside its slab, with no minimum image needed: done
      if (fabs(x[i][d] - center) <= half) continue;
      double u = offset_from_center(m, x[i][d]);

      // in a periodic dimension an atom that crossed a wall by more than half the gap
      // between the slab and its periodic image shows up beyond the opposite wall in the
      // minimum image; the sign of the velocity that just moved it tells which wall it
      // crossed (it was inside before the step)

      if (domain->periodicity[d]) {
        if (u < -half && v[i][d] > 0.0)
          u += domain->prd[d];
        else if (u > half && v[i][d] < 0.0)
          u -= domain->prd[d];
      }

      double ureflected;
      if (u < -half)
        ureflected = -2.0 * half - u;
      else if (u > half)
        ureflected = 2.0 * half - u;
      else
        continue;

      // one mirror image is enough unless the step is longer than the slab

      if (ureflected < -half || ureflected > half) step_too_long(i, d);
      x[i][d] += ureflected - u;
      v[i][d] = -v[i][d];
      nreflect++;
    }
  }
}

/* ---------------------------------------------------------------------- */

void FixReflectInternal::step_too_long(int i, int d)
{
  error->one(FLERR,
             "Fix reflect/internal " + std::string(id) + ": atom " + std::to_string(atom->tag[i]) +
                 " moved farther than the " + DIMNAME[d] + " slab width in one step at step " +
                 std::to_string(update->ntimestep) + " (|v" + DIMNAME[d] + "| dt = " +
                 std::to_string(fabs(atom->v[i][d]) * update->dt) + "); the timestep is too large");
}

/* ----------------------------------------------------------------------
   total number of reflections since the fix was defined
------------------------------------------------------------------------- */

double FixReflectInternal::compute_scalar()
{
  bigint total;
  MPI_Allreduce(&nreflect, &total, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  return (double) total;
}

/* ---------------------------------------------------------------------- */

void FixReflectInternal::write_restart(FILE *fp)
{
  double total = compute_scalar();
  if (comm->me == 0) {
    int size = sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&total, sizeof(double), 1, fp);
  }
}

/* ---------------------------------------------------------------------- */

void FixReflectInternal::restart(char *buf)
{
  double total;
  memcpy(&total, buf, sizeof(double));
  nreflect = (comm->me == 0) ? (bigint) total : 0;
}

/* ----------------------------------------------------------------------
   number of group atoms owned by this proc that are outside their slab
------------------------------------------------------------------------- */

bigint FixReflectInternal::count_outside()
{
  double **x = atom->x;
  int *mask = atom->mask;
  int nlocal = atom->nlocal;
  bigint n = 0;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    for (int m = 0; m < nslab; m++) {
      const double u = offset_from_center(m, x[i][slabdim[m]]);
      if (fabs(u) > 0.5 * (hi[m] - lo[m])) {
        n++;
        break;
      }
    }
  }
  return n;
}

/* ----------------------------------------------------------------------
   coordinate relative to the centre of slab m, minimum image if periodic
------------------------------------------------------------------------- */

double FixReflectInternal::offset_from_center(int m, double coord) const
{
  const int d = slabdim[m];
  double u = coord - 0.5 * (lo[m] + hi[m]);
  if (domain->periodicity[d] && fabs(u) > 0.5 * (hi[m] - lo[m])) u = remainder(u, domain->prd[d]);
  return u;
}
