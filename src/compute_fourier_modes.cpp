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

   as Re, Im pairs: 6 values per k in 2d, 4 in 3d.  One pass over the atoms
   (compute_vector).
------------------------------------------------------------------------- */

#include "compute_fourier_modes.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "update.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <string>

using namespace LAMMPS_NS;

// the global vector's length is an int, and the table of wave vectors is made at once
static constexpr double MAX_VALUES = 1.0e8;
// atoms whose phases are tabulated together (the table stays in the L1 or L2 cache)
static constexpr int CHUNK = 128;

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
  const double estimate = (dim == 2) ? 0.5 * M_PI * nmax * nmax
                                     : 2.0 * M_PI / 3.0 * nmax * nmax * nmax;
  nvalues = (dim == 2) ? 6 : 4;
  if (estimate * nvalues > MAX_VALUES)
    error->all(FLERR,
               "Compute fourier/modes: nmax = " + std::string(arg[3]) + " gives about " +
                   std::to_string((long long) (estimate * nvalues)) + " values in " +
                   std::to_string(dim) + "d; the limit is " +
                   std::to_string((long long) MAX_VALUES));

  check_box();

  // one of each +-k pair: the first nonzero component of n positive

  std::vector<std::array<int, 4>> found;    // |n|^2, nx, ny, nz
  const int nzmax = (dim == 3) ? nmax : 0;
  const int n2max = nmax * nmax;
  for (int nx = 0; nx <= nmax; nx++)
    for (int ny = -nmax; ny <= nmax; ny++)
      for (int nz = -nzmax; nz <= nzmax; nz++) {
        const int n2 = nx * nx + ny * ny + nz * nz;
        if (n2 == 0 || n2 > n2max) continue;
        if (nx == 0 && (ny < 0 || (ny == 0 && nz < 0))) continue;
        found.push_back({n2, nx, ny, nz});
      }
  std::sort(found.begin(), found.end());
  nk = (int) found.size();
  for (const auto &row : found) nvec.insert(nvec.end(), row.begin() + 1, row.end());

  vector_flag = 1;
  size_vector = nk * nvalues;
  extvector = 1;    // sums over the atoms of the group

  vector = new double[size_vector];
  std::fill(vector, vector + size_vector, 0.0);
  local.assign(size_vector, 0.0);
  sums.assign((size_t) nk * 2 * (dim + 1), 0.0);
  table.assign((size_t) CHUNK * (dim + dim * 2 * (nmax + 1)), 0.0);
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

/* ----------------------------------------------------------------------
   the sums of one chunk of atoms (n of them, stored by column in `chunk`) for
   every wave vector: A_0 = sum exp(i k.r), A_d = sum v_d exp(i k.r), d < dim,
   as Re, Im pairs in acc (2 (dim + 1) per wave vector)
------------------------------------------------------------------------- */

template <int DIM>
static void chunk_sums(int n, int nk, int nmax, const int *nvec, const double *chunk, double *acc)
{
  // columns: v_0 .. v_{DIM-1}, then per dimension cos(m theta), sin(m theta) for m = 0..nmax
  const int stride = CHUNK;
  const double *v[DIM];
  for (int d = 0; d < DIM; d++) v[d] = chunk + d * stride;
  auto cosine = [&](int d, int m) {
    return chunk + (DIM + d * 2 * (nmax + 1) + m) * stride;
  };
  auto sine = [&](int d, int m) {
    return chunk + (DIM + d * 2 * (nmax + 1) + (nmax + 1) + m) * stride;
  };

  for (int q = 0; q < nk; q++) {
    const int *nq = nvec + 3 * q;
    const double *c[DIM], *s[DIM];
    double sign[DIM];
    for (int d = 0; d < DIM; d++) {
      c[d] = cosine(d, std::abs(nq[d]));
      s[d] = sine(d, std::abs(nq[d]));
      sign[d] = (nq[d] < 0) ? -1.0 : 1.0;    // exp(-i m theta) = cos(m theta) - i sin(m theta)
    }
    double a0r = 0.0, a0i = 0.0, a1r = 0.0, a1i = 0.0, a2r = 0.0, a2i = 0.0, a3r = 0.0, a3i = 0.0;
#pragma omp simd reduction(+ : a0r, a0i, a1r, a1i, a2r, a2i, a3r, a3i)
    for (int j = 0; j < n; j++) {
      double pr = c[0][j], pi = sign[0] * s[0][j];
      for (int d = 1; d < DIM; d++) {
        const double qr = c[d][j], qi = sign[d] * s[d][j];
        const double r = pr * qr - pi * qi;
        pi = pr * qi + pi * qr;
        pr = r;
      }
      a0r += pr;
      a0i += pi;
      a1r += v[0][j] * pr;
      a1i += v[0][j] * pi;
      a2r += v[1][j] * pr;
      a2i += v[1][j] * pi;
      if (DIM == 3) {
        a3r += v[DIM - 1][j] * pr;
        a3i += v[DIM - 1][j] * pi;
      }
    }
    double *out = acc + (size_t) q * 2 * (DIM + 1);
    out[0] += a0r;
    out[1] += a0i;
    out[2] += a1r;
    out[3] += a1i;
    out[4] += a2r;
    out[5] += a2i;
    if (DIM == 3) {
      out[6] += a3r;
      out[7] += a3i;
    }
  }
}

/* ----------------------------------------------------------------------
   one pass over the group's atoms in chunks of CHUNK: per atom one sine and
   cosine per dimension, the other multiples of the angle by complex products
   (relative error of order nmax epsilon), then per wave vector a product of
   the dimensions' phases and the sums A_0, A_d; rho_k = A_0, j_L = k_hat.A,
   j_T = t_hat.A
------------------------------------------------------------------------- */

void ComputeFourierModes::compute_vector()
{
  invoked_vector = update->ntimestep;

  const int dim = domain->dimension;
  const int width = 2 * (dim + 1);    // A_0, A_x, A_y[, A_z] per wave vector, Re and Im
  std::fill(sums.begin(), sums.end(), 0.0);

  double **x = atom->x;
  double **v = atom->v;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int stride = CHUNK;
  double *chunk = table.data();

  int n = 0;
  auto flush = [&]() {
    if (n == 0) return;
    for (int d = 0; d < dim; d++) {
      double *c = chunk + (dim + d * 2 * (nmax + 1)) * stride;
      double *s = c + (nmax + 1) * stride;
      for (int m = 2; m <= nmax; m++)
        for (int j = 0; j < n; j++) {
          c[m * stride + j] =
              c[(m - 1) * stride + j] * c[stride + j] - s[(m - 1) * stride + j] * s[stride + j];
          s[m * stride + j] =
              c[(m - 1) * stride + j] * s[stride + j] + s[(m - 1) * stride + j] * c[stride + j];
        }
    }
    if (dim == 2)
      chunk_sums<2>(n, nk, nmax, nvec.data(), chunk, sums.data());
    else
      chunk_sums<3>(n, nk, nmax, nvec.data(), chunk, sums.data());
    n = 0;
  };

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    for (int d = 0; d < dim; d++) {
      chunk[d * stride + n] = v[i][d];
      double *c = chunk + (dim + d * 2 * (nmax + 1)) * stride;
      double *s = c + (nmax + 1) * stride;
      const double theta = 2.0 * M_PI * x[i][d] / domain->prd[d];
      c[n] = 1.0;
      s[n] = 0.0;
      c[stride + n] = cos(theta);    // with sin(theta): one sincos call at -O2 (GCC)
      s[stride + n] = sin(theta);
    }
    if (++n == CHUNK) flush();
  }
  flush();

  // rho_k, j_L,k = k_hat . A, j_T,k = (z x k_hat) . A (2d)

  for (int q = 0; q < nk; q++) {
    double kvec[3] = {0.0, 0.0, 0.0}, k2 = 0.0;
    for (int d = 0; d < dim; d++) {
      kvec[d] = 2.0 * M_PI * nvec[3 * q + d] / domain->prd[d];
      k2 += kvec[d] * kvec[d];
    }
    const double knorm = sqrt(k2);
    const double *a = &sums[(size_t) q * width];
    double *out = &local[(size_t) q * nvalues];
    out[0] = a[0];
    out[1] = a[1];
    out[2] = out[3] = 0.0;
    for (int d = 0; d < dim; d++) {
      out[2] += kvec[d] / knorm * a[2 + 2 * d];
      out[3] += kvec[d] / knorm * a[3 + 2 * d];
    }
    if (dim == 2) {
      const double tx = -kvec[1] / knorm, ty = kvec[0] / knorm;
      out[4] = tx * a[2] + ty * a[4];
      out[5] = tx * a[3] + ty * a[5];
    }
  }

  MPI_Allreduce(local.data(), vector, size_vector, MPI_DOUBLE, MPI_SUM, world);
}

/* ---------------------------------------------------------------------- */

double ComputeFourierModes::memory_usage()
{
  return (double) (2 * size_vector + sums.size() + table.size()) * sizeof(double) +
      (double) nvec.size() * sizeof(int);
}
