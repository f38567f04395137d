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
#include "neighbor.h"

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
   forces of all atoms of a half neighbor list in the 2d one-type case:
   each atom i gets the sum of its pair forces, each neighbor j < jlimit
   (all of them with newton_pair, local ones only without) the opposite.
   Three forms, chosen at load time by what the CPU has, so that one build
   of the plugin runs everywhere:
   - AVX-512: one fused pass, 8 neighbors at a time with gathers and
     scatters (a neighbor list holds each j once, so the 8 scattered lanes
     never collide), two atoms i at a time: their two independent chains
     hide the latency of the square root; their scatters run one after the
     other, so a neighbor the two share is updated twice, not once;
   - AVX2+FMA and plain: per atom, the separations are gathered into
     buffers, the arithmetic (sqrt included) runs on contiguous arrays,
     which GCC vectorizes, and the forces are scattered in a last loop.
------------------------------------------------------------------------- */

namespace {
struct HalfList {
  const int *ilist;
  int inum;
  const int *numneigh;
  int *const *firstneigh;
};

typedef void (*ListForces2d)(const double *, double *, const HalfList &, int, double, double,
                             double *, double *);

inline __attribute__((always_inline)) void list_forces_2d(const double *x, double *f,
                                                          const HalfList &list, int jlimit,
                                                          double hinv, double fcoeff,
                                                          double *__restrict fxj,
                                                          double *__restrict fyj)
{
  for (int ii = 0; ii < list.inum; ii++) {
    const int i = list.ilist[ii];
    const int *const jlist = list.firstneigh[i];
    const int jnum = list.numneigh[i];
    const double xtmp = x[3 * i];
    const double ytmp = x[3 * i + 1];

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
    f[3 * i] += fx;
    f[3 * i + 1] += fy;
  }
}

void list_forces_2d_generic(const double *x, double *f, const HalfList &list, int jlimit,
                            double hinv, double fcoeff, double *fxj, double *fyj)
{
  list_forces_2d(x, f, list, jlimit, hinv, fcoeff, fxj, fyj);
}

#if defined(__x86_64__)
__attribute__((target("avx2,fma"))) void list_forces_2d_avx2(const double *x, double *f,
                                                             const HalfList &list, int jlimit,
                                                             double hinv, double fcoeff,
                                                             double *fxj, double *fyj)
{
  list_forces_2d(x, f, list, jlimit, hinv, fcoeff, fxj, fyj);
}

// GCC 12 warns that the _mm512_undefined_pd() inside its own intrinsics is uninitialized
// (GCC bug 105593, fixed in GCC 13)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// one atom's neighbors jj .. jj + 7 of its list: the pair forces (fx, fy), zero in the
// lanes past the list's end, and their neighbors' offsets 3 j in x and f
struct Chunk8 {
  __m512d fx, fy;
  __m256i j3;
  __mmask8 owned;    // lanes whose neighbor takes the opposite force (j < jlimit)
};

__attribute__((target("avx512f,avx512vl"), always_inline)) inline Chunk8 chunk_forces(
    const double *x, const int *jlist, int left, __m512d xi, __m512d yi, __m512d hinv,
    __m512d fcoeff, __m256i jlimit)
{
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d zero = _mm512_setzero_pd();
  const __mmask8 lanes = left >= 8 ? 0xFF : left <= 0 ? 0 : (__mmask8) ((1u << left) - 1u);
  const __m256i j = _mm256_maskz_loadu_epi32(lanes, jlist);
  const __m256i j3 = _mm256_add_epi32(j, _mm256_add_epi32(j, j));
  const __m512d delx = _mm512_sub_pd(xi, _mm512_mask_i32gather_pd(xi, lanes, j3, x, 8));
  const __m512d dely = _mm512_sub_pd(yi, _mm512_mask_i32gather_pd(yi, lanes, j3, x + 1, 8));
  // lanes past the list end have delx = dely = 0, hence w = 1: mask their force out
  const __m512d r = _mm512_sqrt_pd(_mm512_fmadd_pd(delx, delx, _mm512_mul_pd(dely, dely)));
  const __m512d w = _mm512_max_pd(_mm512_fnmadd_pd(r, hinv, one), zero);
  const __m512d fpair = _mm512_maskz_mul_pd(lanes, fcoeff, _mm512_mul_pd(w, w));
  return {_mm512_mul_pd(delx, fpair), _mm512_mul_pd(dely, fpair), j3,
          (__mmask8) (lanes & _mm256_cmplt_epi32_mask(j, jlimit))};
}

__attribute__((target("avx512f,avx512vl"), always_inline)) inline void scatter_opposite(
    double *f, const Chunk8 &chunk)
{
  const __m512d zero = _mm512_setzero_pd();
  const __m512d fxj = _mm512_mask_i32gather_pd(zero, chunk.owned, chunk.j3, f, 8);
  const __m512d fyj = _mm512_mask_i32gather_pd(zero, chunk.owned, chunk.j3, f + 1, 8);
  _mm512_mask_i32scatter_pd(f, chunk.owned, chunk.j3, _mm512_sub_pd(fxj, chunk.fx), 8);
  _mm512_mask_i32scatter_pd(f + 1, chunk.owned, chunk.j3, _mm512_sub_pd(fyj, chunk.fy), 8);
}

__attribute__((target("avx512f,avx512vl"))) void list_forces_2d_avx512(
    const double *x, double *f, const HalfList &list, int jlimit, double hinv, double fcoeff,
    double *, double *)
{
  const __m512d vhinv = _mm512_set1_pd(hinv);
  const __m512d vfcoeff = _mm512_set1_pd(fcoeff);
  const __m256i vjlimit = _mm256_set1_epi32(jlimit);

  // atoms a and b = the next one (or a again, with no neighbors, at the end of the list)
  for (int ii = 0; ii < list.inum; ii += 2) {
    const int a = list.ilist[ii];
    const bool pair = ii + 1 < list.inum;
    const int b = pair ? list.ilist[ii + 1] : a;
    const int *const jlist_a = list.firstneigh[a];
    const int *const jlist_b = list.firstneigh[b];
    const int jnum_a = list.numneigh[a];
    const int jnum_b = pair ? list.numneigh[b] : 0;
    const __m512d xa = _mm512_set1_pd(x[3 * a]), ya = _mm512_set1_pd(x[3 * a + 1]);
    const __m512d xb = _mm512_set1_pd(x[3 * b]), yb = _mm512_set1_pd(x[3 * b + 1]);
    __m512d fxa = _mm512_setzero_pd(), fya = fxa, fxb = fxa, fyb = fxa;

    const int jnum = jnum_a > jnum_b ? jnum_a : jnum_b;
    for (int jj = 0; jj < jnum; jj += 8) {
      const Chunk8 ca = chunk_forces(x, jlist_a + jj, jnum_a - jj, xa, ya, vhinv, vfcoeff,
                                     vjlimit);
      const Chunk8 cb = chunk_forces(x, jlist_b + jj, jnum_b - jj, xb, yb, vhinv, vfcoeff,
                                     vjlimit);
      fxa = _mm512_add_pd(fxa, ca.fx);
      fya = _mm512_add_pd(fya, ca.fy);
      fxb = _mm512_add_pd(fxb, cb.fx);
      fyb = _mm512_add_pd(fyb, cb.fy);
      scatter_opposite(f, ca);
      scatter_opposite(f, cb);
    }
    f[3 * a] += _mm512_reduce_add_pd(fxa);
    f[3 * a + 1] += _mm512_reduce_add_pd(fya);
    if (pair) {
      f[3 * b] += _mm512_reduce_add_pd(fxb);
      f[3 * b + 1] += _mm512_reduce_add_pd(fyb);
    }
  }
}
#pragma GCC diagnostic pop
#endif

struct Kernel2d {
  ListForces2d forces;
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
    return {&list_forces_2d_avx512, "avx512"};
  if ((want == "avx512" || want == "avx2") && __builtin_cpu_supports("avx2") &&
      __builtin_cpu_supports("fma"))
    return {&list_forces_2d_avx2, "avx2"};
#endif
  return {&list_forces_2d_generic, "generic"};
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
    // without newton_pair the forces on ghost neighbors are not accumulated
    const int jlimit = NEWTON_PAIR ? INT_MAX : nlocal;
    lucy_kernel_2d.forces(x, f, {ilist, inum, numneigh, firstneigh}, jlimit, hinv[1][1],
                          fcoeff[1][1], fxbuf, fybuf);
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
        if (ONETYPE)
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
   the Lucy fluid's case, with its own kernel: 2d, one atom type, no bonds
------------------------------------------------------------------------- */

bool PairLucy::one_type_2d() const
{
  return (atom->ntypes == 1) && (atom->molecular == Atom::ATOMIC) && (domain->dimension == 2);
}

/* ----------------------------------------------------------------------
   the default half list, the fast path's scratch; say which kernel the 2d one-type case runs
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

  // scratch of the avx2 and generic kernels, one slot per neighbor of an atom: no list holds
  // more than neighbor->oneatom (LAMMPS stops with a list overflow error beyond)
  if (neighbor->oneatom > maxpairbuf) {
    maxpairbuf = neighbor->oneatom;
    memory->grow(fxbuf, maxpairbuf, "pair:fxbuf");
    memory->grow(fybuf, maxpairbuf, "pair:fybuf");
  }
  if (one_type_2d() && comm->me == 0)
    utils::logmesg(lmp, std::string("pair lucy: 2d one-type kernel ") + lucy_kernel_2d.name +
                       "\n");
}

/* ----------------------------------------------------------------------
   Pair::ev_tally() for a 2d pair (delz = 0), inlined: the sampling steps of
   the Lucy fluid (per-atom energy and virial for compute heat/flux) tally
   every pair.  The same sums in the same order as ev_tally().
------------------------------------------------------------------------- */

template <int NEWTON_PAIR>
inline void PairLucy::tally_2d(int i, int j, int nlocal, double evdwl, double fpair,
                               double delx, double dely)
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
