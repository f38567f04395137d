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

#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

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

PairLucy::PairLucy(LAMMPS *lmp) : Pair(lmp), maxpairbuf(0), fxbuf(nullptr), fybuf(nullptr)
{
  writedata = 1;
}

/* ---------------------------------------------------------------------- */

PairLucy::~PairLucy()
{
  if (copymode) return;

  memory->destroy(fxbuf);
  memory->destroy(fybuf);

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

/* ----------------------------------------------------------------------
   forces between one atom i and its neighbors in the 2d one-type case:
   adds the pair forces to f[j] for every neighbor j < jlimit (all of them
   with newton_pair, local ones only without) and returns their sum for i.
   Three forms, chosen at load time by what the CPU has, so that one build
   of the plugin runs everywhere:
   - AVX-512: one fused pass, 8 neighbors at a time with gathers and
     scatters; a neighbor list holds each j once, so the 8 scattered lanes
     never collide;
   - AVX2+FMA and plain: the separations are gathered into buffers, the
     arithmetic (sqrt included) runs on contiguous arrays, which GCC
     vectorizes, and the forces are scattered in a last loop.
------------------------------------------------------------------------- */

namespace {
typedef void (*NeighborForces2d)(const double *, double *, const int *, int, int, double,
                                 double, double, double, double *, double *, double &,
                                 double &);

inline __attribute__((always_inline)) void neighbor_forces_2d(
    const double *x, double *f, const int *jlist, int jnum, int jlimit, double xtmp,
    double ytmp, double hinv, double fcoeff, double *__restrict fxj, double *__restrict fyj,
    double &fxi, double &fyi)
{
  // gather the separations (GCC does not vectorize this strided gather) ...
  for (int jj = 0; jj < jnum; jj++) {
    const int j = jlist[jj];
    fxj[jj] = xtmp - x[3 * j];
    fyj[jj] = ytmp - x[3 * j + 1];
  }

  // ... then the arithmetic, sqrt included, runs on contiguous arrays
#pragma omp simd
  for (int jj = 0; jj < jnum; jj++) {
    const double delx = fxj[jj];
    const double dely = fyj[jj];
    const double u = 1.0 - sqrt(delx * delx + dely * dely) * hinv;
    const double w = u > 0.0 ? u : 0.0;
    const double fpair = fcoeff * w * w;
    fxj[jj] = delx * fpair;
    fyj[jj] = dely * fpair;
  }

  double fx = 0.0, fy = 0.0;
  for (int jj = 0; jj < jnum; jj++) {
    fx += fxj[jj];
    fy += fyj[jj];
    const int j = jlist[jj];
    if (j < jlimit) {
      f[3 * j] -= fxj[jj];
      f[3 * j + 1] -= fyj[jj];
    }
  }
  fxi += fx;
  fyi += fy;
}

void neighbor_forces_2d_generic(const double *x, double *f, const int *jlist, int jnum,
                                int jlimit, double xtmp, double ytmp, double hinv,
                                double fcoeff, double *fxj, double *fyj, double &fxi,
                                double &fyi)
{
  neighbor_forces_2d(x, f, jlist, jnum, jlimit, xtmp, ytmp, hinv, fcoeff, fxj, fyj, fxi, fyi);
}

#if defined(__x86_64__)
__attribute__((target("avx2,fma"))) void neighbor_forces_2d_avx2(
    const double *x, double *f, const int *jlist, int jnum, int jlimit, double xtmp,
    double ytmp, double hinv, double fcoeff, double *fxj, double *fyj, double &fxi, double &fyi)
{
  neighbor_forces_2d(x, f, jlist, jnum, jlimit, xtmp, ytmp, hinv, fcoeff, fxj, fyj, fxi, fyi);
}

// GCC 12 warns that the _mm512_undefined_pd() inside its own intrinsics is uninitialized
// (GCC bug 105593, fixed in GCC 13)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f,avx512vl"))) void neighbor_forces_2d_avx512(
    const double *x, double *f, const int *jlist, int jnum, int jlimit, double xtmp,
    double ytmp, double hinv, double fcoeff, double *, double *, double &fxi, double &fyi)
{
  const __m512d xi = _mm512_set1_pd(xtmp);
  const __m512d yi = _mm512_set1_pd(ytmp);
  const __m512d vhinv = _mm512_set1_pd(hinv);
  const __m512d vfcoeff = _mm512_set1_pd(fcoeff);
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d zero = _mm512_setzero_pd();
  const __m256i vjlimit = _mm256_set1_epi32(jlimit);
  __m512d fxsum = zero, fysum = zero;

  for (int jj = 0; jj < jnum; jj += 8) {
    const int left = jnum - jj;
    const __mmask8 lanes = left >= 8 ? 0xFF : (__mmask8) ((1u << left) - 1u);
    const __m256i j = _mm256_maskz_loadu_epi32(lanes, jlist + jj);
    const __m256i j3 = _mm256_add_epi32(j, _mm256_add_epi32(j, j));
    const __m512d delx = _mm512_sub_pd(xi, _mm512_mask_i32gather_pd(xi, lanes, j3, x, 8));
    const __m512d dely = _mm512_sub_pd(yi, _mm512_mask_i32gather_pd(yi, lanes, j3, x + 1, 8));
    // lanes past the list end have delx = dely = 0, hence w = 1: mask their force out
    const __m512d r = _mm512_sqrt_pd(_mm512_fmadd_pd(delx, delx, _mm512_mul_pd(dely, dely)));
    const __m512d w = _mm512_max_pd(_mm512_fnmadd_pd(r, vhinv, one), zero);
    const __m512d fpair = _mm512_maskz_mul_pd(lanes, vfcoeff, _mm512_mul_pd(w, w));
    const __m512d fx = _mm512_mul_pd(delx, fpair);
    const __m512d fy = _mm512_mul_pd(dely, fpair);
    fxsum = _mm512_add_pd(fxsum, fx);
    fysum = _mm512_add_pd(fysum, fy);

    const __mmask8 owned = lanes & _mm256_cmplt_epi32_mask(j, vjlimit);
    const __m512d fxj = _mm512_mask_i32gather_pd(zero, owned, j3, f, 8);
    const __m512d fyj = _mm512_mask_i32gather_pd(zero, owned, j3, f + 1, 8);
    _mm512_mask_i32scatter_pd(f, owned, j3, _mm512_sub_pd(fxj, fx), 8);
    _mm512_mask_i32scatter_pd(f + 1, owned, j3, _mm512_sub_pd(fyj, fy), 8);
  }
  fxi += _mm512_reduce_add_pd(fxsum);
  fyi += _mm512_reduce_add_pd(fysum);
}
#pragma GCC diagnostic pop
#endif

struct Kernel2d {
  NeighborForces2d forces;
  const char *name;
};

// the fastest kernel the CPU runs, or the one the environment variable LUCY_SIMD names
// (avx512, avx2 or generic: to compare them, or to rule one out); a name the CPU cannot
// run falls back to the next slower one, an unknown name is reported by init_style()
Kernel2d select_kernel_2d()
{
  const char *requested = getenv("LUCY_SIMD");
  const std::string want = requested ? requested : "avx512";
#if defined(__x86_64__)
  __builtin_cpu_init();
  if (want == "avx512" && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl"))
    return {&neighbor_forces_2d_avx512, "avx512"};
  if ((want == "avx512" || want == "avx2") && __builtin_cpu_supports("avx2") &&
      __builtin_cpu_supports("fma"))
    return {&neighbor_forces_2d_avx2, "avx2"};
#endif
  return {&neighbor_forces_2d_generic, "generic"};
}

const Kernel2d lucy_kernel_2d = select_kernel_2d();
}    // namespace

/* ---------------------------------------------------------------------- */

void PairLucy::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  // the Lucy fluid's case, a 2d system of one atom type without special
  // bonds, makes the coefficients loop constants, the neighbor indices plain
  // and z irrelevant

  const bool onetype = one_type_2d();
  if (evflag) {
    if (force->newton_pair) {
      if (onetype) eval<1, 1, 1>(); else eval<1, 1, 0>();
    } else {
      if (onetype) eval<1, 0, 1>(); else eval<1, 0, 0>();
    }
  } else {
    if (force->newton_pair) {
      if (onetype) eval<0, 1, 1>(); else eval<0, 1, 0>();
    } else {
      if (onetype) eval<0, 0, 1>(); else eval<0, 0, 0>();
    }
  }

  if (vflag_fdotr) virial_fdotr_compute();
}

/* ---------------------------------------------------------------------- */

template <int EVFLAG, int NEWTON_PAIR, int ONETYPE> void PairLucy::eval()
{
  constexpr int DIM = ONETYPE ? 2 : 3;
  double evdwl = 0.0;

  // x and f are contiguous 3-vectors: index them flat
  const double *const x = atom->x[0];
  double *const f = atom->f[0];
  const int *const type = atom->type;
  const int nlocal = atom->nlocal;
  const double *const special_lj = force->special_lj;

  const int inum = list->inum;
  const int *const ilist = list->ilist;
  const int *const numneigh = list->numneigh;
  int **const firstneigh = list->firstneigh;

  if (ONETYPE && !EVFLAG) {
    const double hinv11 = hinv[1][1];
    const double fcoeff11 = fcoeff[1][1];
    // without newton_pair the forces on ghost neighbors are not accumulated
    const int jlimit = NEWTON_PAIR ? INT_MAX : nlocal;
    for (int ii = 0; ii < inum; ii++) {
      const int i = ilist[ii];
      const int *const jlist = firstneigh[i];
      const int jnum = numneigh[i];
      if (jnum > maxpairbuf) {
        maxpairbuf = jnum;
        memory->grow(fxbuf, maxpairbuf, "pair:fxbuf");
        memory->grow(fybuf, maxpairbuf, "pair:fybuf");
      }
      lucy_kernel_2d.forces(x, f, jlist, jnum, jlimit, x[3 * i], x[3 * i + 1], hinv11,
                              fcoeff11, fxbuf, fybuf, f[3 * i], f[3 * i + 1]);
    }
    return;
  }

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
        ev_tally(i, j, nlocal, NEWTON_PAIR, evdwl, 0.0, fpair, delx, dely, delz);
      }
    }
    f[3 * i] += fxtmp;
    f[3 * i + 1] += fytmp;
    if (DIM == 3) f[3 * i + 2] += fztmp;
  }
}

/* ----------------------------------------------------------------------
   the Lucy fluid's case, with its own kernel: 2d, one atom type, no bonds
------------------------------------------------------------------------- */

bool PairLucy::one_type_2d() const
{
  return (atom->ntypes == 1) && (atom->molecular == Atom::ATOMIC) && (domain->dimension == 2);
}

/* ----------------------------------------------------------------------
   the default half list; say which kernel the 2d one-type case runs
------------------------------------------------------------------------- */

void PairLucy::init_style()
{
  const char *requested = getenv("LUCY_SIMD");
  if (requested && strcmp(requested, "avx512") != 0 && strcmp(requested, "avx2") != 0 &&
      strcmp(requested, "generic") != 0)
    error->all(FLERR,
               std::string("pair_style lucy: environment variable LUCY_SIMD = '") + requested +
                   "' is not one of avx512, avx2, generic");
  Pair::init_style();
  if (one_type_2d() && comm->me == 0)
    utils::logmesg(lmp, std::string("pair lucy: 2d one-type kernel ") + lucy_kernel_2d.name +
                       "\n");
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
  if (!std::isfinite(h))
    error->all(FLERR,
               std::string("Illegal pair_style lucy command: kernel range h must be a finite "
                           "number, got ") + arg[0]);
  if (h <= 0.0)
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
  if (!std::isfinite(scale_one))
    error->all(FLERR,
               std::string("Incorrect args for pair coefficients: lucy scale must be a finite "
                           "number, got ") + arg[2]);
  if (scale_one < 0.0)
    error->all(FLERR,
               std::string("Incorrect args for pair coefficients: lucy scale must be >= 0, got ") +
                   arg[2]);

  double cut_one = cut_global;
  if (narg == 4) cut_one = utils::numeric(FLERR, arg[3], false, lmp);
  if (!std::isfinite(cut_one))
    error->all(FLERR,
               std::string("Incorrect args for pair coefficients: lucy range h must be a finite "
                           "number, got ") + arg[3]);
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
