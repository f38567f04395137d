/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal, compute fourier/modes), built against the
   29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   compute fourier/modes (docs/styles/compute_fourier_modes.rst): for each
   wave vector k = 2 pi (nx/Lx, ny/Ly[, nz/Lz]) with 0 < |n|^2 <= nmax^2 in
   one half space (nx > 0, or nx = 0 and ny > 0, or nx = ny = 0 and nz > 0),
   ordered by |n|^2, then nx, then ny, then nz, the sums over the group

     rho_k   = sum_i exp(i k.r_i)
     j_L,k   = sum_i (k_hat . v_i) exp(i k.r_i)
     j_T,k   = sum_i (t_hat . v_i) exp(i k.r_i)    (2d only; t_hat = z x k_hat)

   as Re, Im pairs: 6 values per k in 2d, 4 in 3d.  One pass over the atoms:
   per atom one sine and cosine per dimension, the phases of the other n by
   complex products, then a product per wave vector.
------------------------------------------------------------------------- */

#include "compute_fourier_modes.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "update.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

using namespace LAMMPS_NS;

// the global vector's length is an int, and the table of wave vectors is made at once
static constexpr double MAX_VALUES = 1.0e8;

/* ---------------------------------------------------------------------- */

ComputeFourierModes::ComputeFourierModes(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), nmax(0), nk(0), nvalues(0)
{
  if (narg != 4)
    error->all(FLERR,
               std::string("Illegal compute fourier/modes command: usage is compute ID group "
                           "fourier/modes nmax (") +
                   std::to_string(narg - 3) + " arguments after the style, expected 1)");

  nmax = utils::inumeric(FLERR, arg[3], false, lmp);
  if (nmax < 1)
    error->all(FLERR,
               "Compute fourier/modes: nmax must be an integer >= 1 (the wave vectors "
               "0 < |n| <= nmax), got " +
                   std::string(arg[3]));

  const int dim = domain->dimension;
  const double estimate =
      (dim == 2) ? 0.5 * M_PI * nmax * nmax : 2.0 * M_PI / 3.0 * nmax * nmax * nmax;
  nvalues = (dim == 2) ? 6 : 4;
  if (estimate * nvalues > MAX_VALUES)
    error->all(FLERR,
               "Compute fourier/modes: nmax = " + std::string(arg[3]) + " gives about " +
                   std::to_string((long long) (estimate * nvalues)) +
                   " values in " + std::to_string(dim) + "d; the limit is " +
                   std::to_string((long long) MAX_VALUES));

  check_box();

  // one of each +-k pair: the first nonzero component of n positive

  std::vector<std::array<int, 4>> table;    // |n|^2, nx, ny, nz
  const int nzmax = (dim == 3) ? nmax : 0;
  const int n2max = nmax * nmax;
  for (int nx = 0; nx <= nmax; nx++)
    for (int ny = -nmax; ny <= nmax; ny++)
      for (int nz = -nzmax; nz <= nzmax; nz++) {
        const int n2 = nx * nx + ny * ny + nz * nz;
        if (n2 == 0 || n2 > n2max) continue;
        if (nx == 0 && (ny < 0 || (ny == 0 && nz < 0))) continue;
        table.push_back({n2, nx, ny, nz});
      }
  std::sort(table.begin(), table.end());
  nk = (int) table.size();
  for (const auto &row : table) nvec.insert(nvec.end(), row.begin() + 1, row.end());

  vector_flag = 1;
  size_vector = nk * nvalues;
  extvector = 1;    // sums over the atoms of the group

  vector = new double[size_vector];
  std::fill(vector, vector + size_vector, 0.0);
  local.assign(size_vector, 0.0);
  phase.assign(2 * 3 * (2 * nmax + 1), 0.0);
}

/* ---------------------------------------------------------------------- */

ComputeFourierModes::~ComputeFourierModes()
{
  delete[] vector;
}

/* ----------------------------------------------------------------------
   the wave vectors k = 2 pi n / L are those of a periodic orthogonal box
------------------------------------------------------------------------- */

void ComputeFourierModes::check_box()
{
  if (domain->triclinic)
    error->all(FLERR,
               std::string("Compute fourier/modes does not support triclinic boxes (its wave "
                           "vectors 2 pi (nx/Lx, ny/Ly, nz/Lz) are those of an orthogonal box)"));
  static const char *const names[3] = {"x", "y", "z"};
  const int periodic[3] = {domain->xperiodic, domain->yperiodic, domain->zperiodic};
  for (int d = 0; d < domain->dimension; d++)
    if (!periodic[d])
      error->all(FLERR,
                 std::string("Compute fourier/modes needs a periodic box: the ") + names[d] +
                     " boundary is not periodic");
}

/* ----------------------------------------------------------------------
   the box can change between definition and run
------------------------------------------------------------------------- */

void ComputeFourierModes::init()
{
  check_box();
}

/* ---------------------------------------------------------------------- */

void ComputeFourierModes::compute_vector()
{
  invoked_vector = update->ntimestep;

  const int dim = domain->dimension;
  const int width = 2 * nmax + 1;
  double kvec[3], khat[3], that[3];
  std::vector<double> kunit(3 * nk), tunit(3 * nk);
  for (int m = 0; m < nk; m++) {
    double k2 = 0.0;
    for (int d = 0; d < 3; d++) {
      kvec[d] = (d < dim) ? 2.0 * M_PI * nvec[3 * m + d] / domain->prd[d] : 0.0;
      k2 += kvec[d] * kvec[d];
    }
    const double knorm = sqrt(k2);
    for (int d = 0; d < 3; d++) khat[d] = kvec[d] / knorm;
    that[0] = -khat[1];    // z x k_hat, the transverse direction of a 2d box
    that[1] = khat[0];
    that[2] = 0.0;
    for (int d = 0; d < 3; d++) {
      kunit[3 * m + d] = khat[d];
      tunit[3 * m + d] = that[d];
    }
  }

  std::fill(local.begin(), local.end(), 0.0);
  double **x = atom->x;
  double **v = atom->v;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  double *re = phase.data();            // re[d * width + nmax + n] = cos(n theta_d)
  double *im = re + 3 * width;          // im[...] = sin(n theta_d)

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;

    // exp(i n theta_d), theta_d = 2 pi x_d / L_d, for n = -nmax..nmax: one sine and cosine,
    // then powers (relative error of order n epsilon)

    for (int d = 0; d < dim; d++) {
      const double theta = 2.0 * M_PI * x[i][d] / domain->prd[d];
      const double c1 = cos(theta), s1 = sin(theta);    // one sincos call at -O2 (GCC)
      double *cr = re + d * width + nmax, *ci = im + d * width + nmax;
      cr[0] = 1.0;
      ci[0] = 0.0;
      for (int n = 1; n <= nmax; n++) {
        cr[n] = cr[n - 1] * c1 - ci[n - 1] * s1;
        ci[n] = cr[n - 1] * s1 + ci[n - 1] * c1;
        cr[-n] = cr[n];
        ci[-n] = -ci[n];
      }
    }

    const double vx = v[i][0], vy = v[i][1], vz = v[i][2];
    for (int m = 0; m < nk; m++) {
      const int *n = &nvec[3 * m];
      double pr = re[nmax + n[0]], pi = im[nmax + n[0]];
      for (int d = 1; d < dim; d++) {
        const double qr = re[d * width + nmax + n[d]], qi = im[d * width + nmax + n[d]];
        const double r = pr * qr - pi * qi;
        pi = pr * qi + pi * qr;
        pr = r;
      }
      const double *kh = &kunit[3 * m];
      const double vl = kh[0] * vx + kh[1] * vy + kh[2] * vz;
      double *out = &local[(size_t) m * nvalues];
      out[0] += pr;
      out[1] += pi;
      out[2] += vl * pr;
      out[3] += vl * pi;
      if (dim == 2) {
        const double *th = &tunit[3 * m];
        const double vt = th[0] * vx + th[1] * vy;
        out[4] += vt * pr;
        out[5] += vt * pi;
      }
    }
  }

  MPI_Allreduce(local.data(), vector, size_vector, MPI_DOUBLE, MPI_SUM, world);
}

/* ---------------------------------------------------------------------- */

double ComputeFourierModes::memory_usage()
{
  return (double) (2 * size_vector + phase.size()) * sizeof(double) +
      (double) nvec.size() * sizeof(int);
}
