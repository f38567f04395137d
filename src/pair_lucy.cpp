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

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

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

namespace LAMMPS_NS {

class LucyNeighList {
 public:
  // the list in the layout of LAMMPS's NeighList: ilist[0 .. inum) the owned
  // atoms (in cell order), numneigh[i] and firstneigh[i] per atom index i
  int inum = 0;
  std::vector<int> ilist, numneigh;
  std::vector<int *> firstneigh;
  int maxneigh = 0;           // longest list of one atom
  double npairs = 0.0;        // pairs in the list (last build)
  double ncandidates = 0.0;   // pairs whose distance was tested (last build)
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

  std::vector<int> pairs;              // every list, atom after atom
  std::vector<int> offset;             // where atom i's list starts in pairs
  std::vector<double> sx, sy, sz;      // coordinates of the atoms in cell order
  std::vector<int> sidx, stype;        // their atom indices and types
  std::vector<int> cellof;             // the cell of each atom (by atom index)
  std::vector<int> cstart, cursor;     // first sorted slot of each cell (ncell + 1)
  std::vector<Row> stencil;
  // the stencil's atoms of one cell: coordinates, indices, types, padded to 8
  std::vector<double> bx, by, bz;
  std::vector<int> bj, btype;
  double lo[3] = {0.0, 0.0, 0.0};      // lower corner of the cells
  double binsize = 1.0, bininv = 1.0;
  int nb[3] = {1, 1, 1};               // cells along x, y, z

  // cell coordinate of v along d, clamped to the grid (monotonic in v)
  int bin(double v, int d) const
  {
    const double t = (v - lo[d]) * bininv;
    if (!(t > 0.0)) return 0;
    if (t >= nb[d] - 1) return nb[d] - 1;
    return static_cast<int>(t);
  }

  void make_stencil(int dim, int newton, double reach);
  template <int DIM, int NEWTON, int ONETYPE>
  void build_lists(int nlocal, double cutsq, double *const *cutneighsq);
};

/* ----------------------------------------------------------------------
   neighbors of atom i (at xi, yi, zi) among the n (a multiple of 8)
   candidates of a cell, written to out (which has room for n + 8);
   their number.  MODE: newton on (j above i) or off (j > i).
------------------------------------------------------------------------- */

namespace {
enum { HALF_NEWTON, HALF_NEWTOFF };

template <int DIM, int ONETYPE, int MODE>
inline int scan_generic(const double *bx, const double *by, const double *bz, const int *bj,
                        const int *btype, int n, int nmixed, double xi, double yi, double zi,
                        int i, double cutsq, const double *cutsqi, int *out)
{
  // candidate k within the cutoff of i (rsq computed as LAMMPS computes it)
  auto within = [&](int k) {
    const double delx = xi - bx[k];
    const double dely = yi - by[k];
    double rsq = delx * delx + dely * dely;
    if (DIM == 3) {
      const double delz = zi - bz[k];
      rsq += delz * delz;
    }
    return static_cast<int>(rsq <= (ONETYPE ? cutsq : cutsqi[btype[k]]));
  };
  int m = 0;
  for (int k = 0; k < n; k++) {
    // newton on: beyond the own row (2d) or layer (3d) every candidate is above i
    if (MODE == HALF_NEWTON && k == nmixed) {
      for (; k < n; k++) {
        out[m] = bj[k];
        m += within(k);
      }
      break;
    }
    const int j = bj[k];
    int keep = within(k);
    if (MODE == HALF_NEWTON) {
      const int up = (by[k] > yi) | ((by[k] == yi) & ((bx[k] > xi) | ((bx[k] == xi) & (j > i))));
      keep &= DIM == 3 ? (bz[k] > zi) | ((bz[k] == zi) & up) : up;
    } else {
      keep &= j > i;
    }
    out[m] = j;
    m += keep;
  }
  return m;
}

typedef int (*ScanOneType)(const double *, const double *, const double *, const int *, int,
                           int, double, double, double, int, double, int *);

template <int DIM, int MODE>
int scan_onetype_generic(const double *bx, const double *by, const double *bz, const int *bj,
                         int n, int nmixed, double xi, double yi, double zi, int i, double cutsq,
                         int *out)
{
  return scan_generic<DIM, 1, MODE>(bx, by, bz, bj, nullptr, n, nmixed, xi, yi, zi, i, cutsq,
                                    nullptr, out);
}

#if defined(__x86_64__)
// 8 candidates at a time: the accepted indices compressed into the low lanes
// and stored as a whole (the 8 - popcount lanes beyond are overwritten later)
template <int DIM, int MODE>
__attribute__((target("avx512f,avx512vl"))) int scan_onetype_avx512(
    const double *bx, const double *by, const double *bz, const int *bj, int n, int, double xi,
    double yi, double zi, int i, double cutsq, int *out)
{
  const __m512d vxi = _mm512_set1_pd(xi), vyi = _mm512_set1_pd(yi), vzi = _mm512_set1_pd(zi);
  const __m512d vcut = _mm512_set1_pd(cutsq);
  const __m256i vi = _mm256_set1_epi32(i);
  int m = 0;
  for (int k = 0; k < n; k += 8) {
    const __m512d xj = _mm512_loadu_pd(bx + k);
    const __m512d yj = _mm512_loadu_pd(by + k);
    const __m512d delx = _mm512_sub_pd(vxi, xj);
    const __m512d dely = _mm512_sub_pd(vyi, yj);
    __m512d rsq = _mm512_add_pd(_mm512_mul_pd(delx, delx), _mm512_mul_pd(dely, dely));
    __m512d zj = vzi;
    if (DIM == 3) {
      zj = _mm512_loadu_pd(bz + k);
      const __m512d delz = _mm512_sub_pd(vzi, zj);
      rsq = _mm512_add_pd(rsq, _mm512_mul_pd(delz, delz));
    }
    const __m256i j = _mm256_loadu_si256((const __m256i *) (bj + k));
    __mmask8 keep = _mm512_cmp_pd_mask(rsq, vcut, _CMP_LE_OQ);
    const __mmask8 later = _mm256_cmpgt_epi32_mask(j, vi);
    if (MODE == HALF_NEWTON) {
      const __mmask8 xup = _mm512_cmp_pd_mask(xj, vxi, _CMP_GT_OQ) |
          (_mm512_cmp_pd_mask(xj, vxi, _CMP_EQ_OQ) & later);
      __mmask8 up = _mm512_cmp_pd_mask(yj, vyi, _CMP_GT_OQ) |
          (_mm512_cmp_pd_mask(yj, vyi, _CMP_EQ_OQ) & xup);
      if (DIM == 3)
        up = _mm512_cmp_pd_mask(zj, vzi, _CMP_GT_OQ) |
            (_mm512_cmp_pd_mask(zj, vzi, _CMP_EQ_OQ) & up);
      keep &= up;
    } else {
      keep &= later;
    }
    _mm256_storeu_si256((__m256i *) (out + m), _mm256_maskz_compress_epi32(keep, j));
    m += __builtin_popcount((unsigned) keep);
  }
  return m;
}
#endif

// the scans of the one-type case [dim - 2][newton]: the AVX-512 ones where the
// 2d kernel is the AVX-512 one (LUCY_SIMD rules both), the plain ones elsewhere
struct OneTypeScans {
  ScanOneType scan[2][2];
};

OneTypeScans select_scans()
{
#if defined(__x86_64__)
  if (strcmp(lucy_kernel_2d.name, "avx512") == 0)
    return {{{&scan_onetype_avx512<2, HALF_NEWTOFF>, &scan_onetype_avx512<2, HALF_NEWTON>},
             {&scan_onetype_avx512<3, HALF_NEWTOFF>, &scan_onetype_avx512<3, HALF_NEWTON>}}};
#endif
  return {{{&scan_onetype_generic<2, HALF_NEWTOFF>, &scan_onetype_generic<2, HALF_NEWTON>},
           {&scan_onetype_generic<3, HALF_NEWTOFF>, &scan_onetype_generic<3, HALF_NEWTON>}}};
}

const OneTypeScans lucy_scans = select_scans();
}    // namespace

/* ---------------------------------------------------------------------- */

bool LucyNeighList::build(const double *x, const int *type, int nlocal, int nall,
                          int dimension, int newton, int ntypes, double cutmax,
                          double *const *cutneighsq, double binsize_user)
{
  valid = false;
  built_nlocal = nlocal;
  built_nall = nall;
  inum = 0;
  maxneigh = 0;
  npairs = ncandidates = 0.0;
  const size_t nown = nlocal > 0 ? nlocal : 1;
  if (ilist.size() < nown) {
    ilist.resize(nown);
    numneigh.resize(nown);
    firstneigh.resize(nown);
    offset.resize(nown);
  }
  if (nlocal == 0) {
    valid = true;
    return true;
  }

  // bounding box of the owned and ghost atoms

  const int dim = dimension;
  double hi[3];
  for (int d = 0; d < 3; d++) lo[d] = hi[d] = x[d];
  for (int k = 0; k < nall; k++)
    for (int d = 0; d < dim; d++) {
      const double v = x[3 * k + d];
      lo[d] = v < lo[d] ? v : lo[d];
      hi[d] = v > hi[d] ? v : hi[d];
    }
  double span = 0.0;
  for (int d = 0; d < dim; d++) {
    if (!std::isfinite(lo[d]) || !std::isfinite(hi[d])) return false;
    span = std::max(span, std::max(std::fabs(lo[d]), std::fabs(hi[d])));
  }
  // the stencil is made for a slightly longer cutoff: no pair within the cutoff is lost
  // to the rounding of cell edges (a longer reach only adds candidates the test rejects)
  const double reach = cutmax + 1e-9 * (cutmax + span);

  // cubic cells of half the reach (neigh_modify binsize if given), coarser where the
  // bounding box would need more than about 4 cells per atom

  binsize = binsize_user > 0.0 ? binsize_user : 0.5 * reach;
  const double maxcell = 4.0 * nall + 1024.0;
  for (int attempt = 0; attempt < 64; attempt++) {
    double ncell = 1.0;
    for (int d = 0; d < dim; d++) ncell *= std::floor((hi[d] - lo[d]) / binsize) + 1.0;
    if (ncell <= maxcell) break;
    binsize *= 1.01 * std::pow(ncell / maxcell, 1.0 / dim);
  }
  bininv = 1.0 / binsize;
  nb[2] = 1;
  for (int d = 0; d < dim; d++) nb[d] = static_cast<int>((hi[d] - lo[d]) * bininv) + 1;
  const int ncell = nb[0] * nb[1] * nb[2];
  make_stencil(dim, newton, reach);

  // counting sort of the atoms into the cells, atom index order within a cell

  if (cellof.size() < (size_t) nall) {
    cellof.resize(nall);
    sx.resize(nall);
    sy.resize(nall);
    sz.resize(nall);
    sidx.resize(nall);
    stype.resize(nall);
    bx.resize(nall + 8);
    by.resize(nall + 8);
    bz.resize(nall + 8);
    bj.resize(nall + 8);
    btype.resize(nall + 8);
  }
  cstart.assign(ncell + 1, 0);
  for (int k = 0; k < nall; k++) {
    int c = bin(x[3 * k], 0) + nb[0] * bin(x[3 * k + 1], 1);
    if (dim == 3) c += nb[0] * nb[1] * bin(x[3 * k + 2], 2);
    cellof[k] = c;
    cstart[c + 1]++;
  }
  for (int c = 0; c < ncell; c++) cstart[c + 1] += cstart[c];
  cursor.assign(cstart.begin(), cstart.end() - 1);
  for (int k = 0; k < nall; k++) {
    const int p = cursor[cellof[k]]++;
    sx[p] = x[3 * k];
    sy[p] = x[3 * k + 1];
    sz[p] = x[3 * k + 2];
    sidx[p] = k;
    stype[p] = type[k];
  }

  const double cutsq = cutneighsq[1][1];
  const bool onetype = ntypes == 1;
  if (dim == 2) {
    if (newton) {
      if (onetype) build_lists<2, 1, 1>(nlocal, cutsq, cutneighsq);
      else build_lists<2, 1, 0>(nlocal, cutsq, cutneighsq);
    } else {
      if (onetype) build_lists<2, 0, 1>(nlocal, cutsq, cutneighsq);
      else build_lists<2, 0, 0>(nlocal, cutsq, cutneighsq);
    }
  } else {
    if (newton) {
      if (onetype) build_lists<3, 1, 1>(nlocal, cutsq, cutneighsq);
      else build_lists<3, 1, 0>(nlocal, cutsq, cutneighsq);
    } else {
      if (onetype) build_lists<3, 0, 1>(nlocal, cutsq, cutneighsq);
      else build_lists<3, 0, 0>(nlocal, cutsq, cutneighsq);
    }
  }
  valid = true;
  return true;
}

/* ----------------------------------------------------------------------
   rows of cells a j within reach of an atom of cell (0, 0, 0) may lie in:
   those whose nearest point is closer than reach, in layers dz >= 0 (3d)
   or rows dy >= 0 (2d) with newton_pair, all around without; the own
   layer's (row's) first
------------------------------------------------------------------------- */

void LucyNeighList::make_stencil(int dim, int newton, double reach)
{
  stencil.clear();
  const int r = static_cast<int>(std::ceil(reach * bininv));
  const double reachsq = reach * reach;
  auto gapsq = [this](int dcell) {
    const double g = (std::abs(dcell) > 1 ? std::abs(dcell) - 1 : 0) * binsize;
    return g * g;
  };
  const int zr = dim == 3 ? r : 0;
  for (int dz = newton ? 0 : -zr; dz <= zr; dz++)
    for (int dy = (newton && dim == 2) ? 0 : -r; dy <= r; dy++) {
      const double gyz = gapsq(dz) + gapsq(dy);
      if (gyz >= reachsq) continue;
      int dx = r;
      while (dx > 0 && gyz + gapsq(dx) >= reachsq) dx--;
      stencil.push_back({dz, dy, dx, newton && (dim == 2 ? dy == 0 : dz == 0)});
    }
}

/* ----------------------------------------------------------------------
   the lists of all owned atoms, cell after cell
------------------------------------------------------------------------- */

template <int DIM, int NEWTON, int ONETYPE>
void LucyNeighList::build_lists(int nlocal, double cutsq, double *const *cutneighsq)
{
  const ScanOneType scan_onetype = lucy_scans.scan[DIM - 2][NEWTON];
  size_t used = 0;
  for (int cz = 0; cz < nb[2]; cz++)
    for (int cy = 0; cy < nb[1]; cy++)
      for (int cx = 0; cx < nb[0]; cx++) {
        const int c = (cz * nb[1] + cy) * nb[0] + cx;
        const int p0 = cstart[c], p1 = cstart[c + 1];
        int p = p0;
        while (p < p1 && sidx[p] >= nlocal) p++;
        if (p == p1) continue;    // no owned atom here

        // the atoms of the cell's stencil into the buffer, padded with atoms far away

        int n = 0, nmixed = 0;
        for (const Row &row : stencil) {
          const int z = cz + row.dz, y = cy + row.dy;
          if (z < 0 || z >= nb[2] || y < 0 || y >= nb[1]) continue;
          const int base = (z * nb[1] + y) * nb[0];
          const int k0 = cstart[base + (cx - row.dx > 0 ? cx - row.dx : 0)];
          const int xhi = cx + row.dx < nb[0] - 1 ? cx + row.dx : nb[0] - 1;
          const int k1 = cstart[base + xhi + 1];
          for (int k = k0; k < k1; k++, n++) {
            bx[n] = sx[k];
            by[n] = sy[k];
            if (DIM == 3) bz[n] = sz[k];
            bj[n] = sidx[k];
            if (!ONETYPE) btype[n] = stype[k];
          }
          if (row.mixed) nmixed = n;
        }
        const int npad = (n + 7) & ~7;
        for (int k = n; k < npad; k++) {
          bx[k] = by[k] = bz[k] = HUGE_VAL;
          bj[k] = -1;
          btype[k] = 1;
        }

        for (; p < p1; p++) {
          const int i = sidx[p];
          if (i >= nlocal) continue;
          if (used + npad + 8 > pairs.size()) pairs.resize(2 * (used + npad + 8));
          int *const out = pairs.data() + used;
          int m;
          if (ONETYPE)
            m = scan_onetype(bx.data(), by.data(), bz.data(), bj.data(), npad, nmixed, sx[p],
                             sy[p], sz[p], i, cutsq, out);
          else if (NEWTON)
            m = scan_generic<DIM, 0, HALF_NEWTON>(bx.data(), by.data(), bz.data(), bj.data(),
                                                  btype.data(), npad, nmixed, sx[p], sy[p],
                                                  sz[p], i, cutsq, cutneighsq[stype[p]], out);
          else
            m = scan_generic<DIM, 0, HALF_NEWTOFF>(bx.data(), by.data(), bz.data(), bj.data(),
                                                   btype.data(), npad, npad, sx[p], sy[p],
                                                   sz[p], i, cutsq, cutneighsq[stype[p]], out);
          offset[i] = (int) used;
          numneigh[i] = m;
          ilist[inum++] = i;
          maxneigh = m > maxneigh ? m : maxneigh;
          used += m;
          ncandidates += n;
        }
      }

  // pairs no longer moves: the lists' addresses
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    firstneigh[i] = pairs.data() + offset[i];
  }
  npairs = (double) used;
}

/* ---------------------------------------------------------------------- */

double LucyNeighList::memory_usage() const
{
  double bytes = 0.0;
  bytes += (double) (ilist.capacity() + numneigh.capacity() + offset.capacity()) * sizeof(int);
  bytes += (double) firstneigh.capacity() * sizeof(int *);
  bytes += (double) pairs.capacity() * sizeof(int);
  bytes += (double) (sx.capacity() + sy.capacity() + sz.capacity()) * sizeof(double);
  bytes += (double) (bx.capacity() + by.capacity() + bz.capacity()) * sizeof(double);
  bytes += (double) (sidx.capacity() + stype.capacity() + cellof.capacity()) * sizeof(int);
  bytes += (double) (bj.capacity() + btype.capacity()) * sizeof(int);
  bytes += (double) (cstart.capacity() + cursor.capacity()) * sizeof(int);
  return bytes;
}

}    // namespace LAMMPS_NS

/* ---------------------------------------------------------------------- */

PairLucy::PairLucy(LAMMPS *lmp) :
    Pair(lmp), maxpairbuf(0), fxbuf(nullptr), fybuf(nullptr), neigh_own(0), ownlist(nullptr),
    half_inum(0), half_ilist(nullptr), half_numneigh(nullptr), half_firstneigh(nullptr)
{
  writedata = 1;
  ownlist = new LucyNeighList;
}

/* ---------------------------------------------------------------------- */

PairLucy::~PairLucy()
{
  if (copymode) return;

  delete ownlist;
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

/* ---------------------------------------------------------------------- */

void PairLucy::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  use_list();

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

  const int inum = half_inum;
  const int *const ilist = half_ilist;
  const int *const numneigh = half_numneigh;
  int **const firstneigh = half_firstneigh;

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
   the half list of this step: LAMMPS's (neigh lammps) or the own one
   (neigh own), which is rebuilt on the steps LAMMPS has reneighbored on
   (neighbor->ago == 0: Neighbor::build() sets it on every reneighboring,
   at the setup of each run or minimization too), and whenever it does not
   match the atoms (a new run, or a change of the atom counts)
------------------------------------------------------------------------- */

void PairLucy::use_list()
{
  if (!neigh_own) {
    half_inum = list->inum;
    half_ilist = list->ilist;
    half_numneigh = list->numneigh;
    half_firstneigh = list->firstneigh;
    return;
  }

  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  if (neighbor->ago == 0 || !ownlist->valid || ownlist->built_nlocal != nlocal ||
      ownlist->built_nall != nall) {
    const double binsize = neighbor->binsizeflag ? neighbor->binsize_user : 0.0;
    if (!ownlist->build(atom->x[0], atom->type, nlocal, nall, domain->dimension,
                        force->newton_pair, atom->ntypes, neighbor->cutneighmax,
                        neighbor->cutneighsq, binsize))
      error->one(FLERR,
                 std::string("pair_style lucy neigh own: an atom coordinate is not finite: "
                             "cannot build the neighbor list"));

    // the avx2 and generic kernels' scratch holds one atom's neighbors
    if (ownlist->maxneigh > maxpairbuf) {
      maxpairbuf = ownlist->maxneigh;
      memory->grow(fxbuf, maxpairbuf, "pair:fxbuf");
      memory->grow(fybuf, maxpairbuf, "pair:fybuf");
    }
  }
  half_inum = ownlist->inum;
  half_ilist = ownlist->ilist.data();
  half_numneigh = ownlist->numneigh.data();
  half_firstneigh = ownlist->firstneigh.data();
}

/* ----------------------------------------------------------------------
   what the own list cannot do: stop with an error that says so
------------------------------------------------------------------------- */

void PairLucy::check_own_list()
{
  const std::string use = ": use pair_style lucy h neigh lammps";
  if (force->pair != this)
    error->all(FLERR, "pair_style lucy neigh own cannot be a sub-style of pair_style hybrid "
                      "(it would list the pairs of all atom types)" + use);
  if (atom->molecular != Atom::ATOMIC)
    error->all(FLERR, "pair_style lucy neigh own supports atomic systems only (no bonds, no "
                      "special neighbors)" + use);
  if (neighbor->nex_type || neighbor->nex_group || neighbor->nex_mol)
    error->all(FLERR, "pair_style lucy neigh own does not support neigh_modify exclude" + use);
  if (neighbor->includegroup)
    error->all(FLERR, "pair_style lucy neigh own does not support neigh_modify include" + use);
}

/* ----------------------------------------------------------------------
   the half list (LAMMPS's: request it; own: check it can be built), the fast path's
   scratch; say which kernel the 2d one-type case runs
------------------------------------------------------------------------- */

void PairLucy::init_style()
{
  const char *requested = getenv("LUCY_SIMD");
  if (requested && strcmp(requested, "avx512") != 0 && strcmp(requested, "avx2") != 0 &&
      strcmp(requested, "generic") != 0)
    error->all(FLERR,
               std::string("pair_style lucy: environment variable LUCY_SIMD = '") + requested +
                   "' is not one of avx512, avx2, generic");
  if (neigh_own) {
    // no request: LAMMPS still reneighbors (exchange, borders within the ghost cutoff
    // neighbor->cutneighmax) and sets neighbor->ago, and compute() builds the list
    check_own_list();
    ownlist->valid = false;
  } else {
    Pair::init_style();
  }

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
  if (neigh_own && comm->me == 0)
    utils::logmesg(lmp, std::string("pair lucy: neigh own: the pair style builds its half "
                                    "neighbor list\n"));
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
  const std::string usage = "pair_style lucy h [neigh lammps|own]";
  if (narg < 1)
    error->all(FLERR, "Illegal pair_style lucy command: expected the kernel range h (" + usage +
                          "), got no arguments");

  double h = utils::numeric(FLERR, arg[0], false, lmp);
  if (!std::isfinite(h))
    error->all(FLERR,
               std::string("Illegal pair_style lucy command: kernel range h must be a finite "
                           "number, got ") + arg[0]);
  if (h <= 0.0)
    error->all(FLERR,
               std::string("Illegal pair_style lucy command: kernel range h must be > 0, got ") +
                   arg[0]);

  // keywords; every pair_style command starts from the defaults

  int own = 0;
  for (int iarg = 1; iarg < narg; iarg += 2) {
    if (strcmp(arg[iarg], "neigh") == 0) {
      if (iarg + 1 >= narg)
        error->all(FLERR, "Illegal pair_style lucy command: keyword neigh needs a value, "
                          "lammps or own (" + usage + ")");
      if (strcmp(arg[iarg + 1], "own") == 0)
        own = 1;
      else if (strcmp(arg[iarg + 1], "lammps") == 0)
        own = 0;
      else
        error->all(FLERR, std::string("Illegal pair_style lucy command: neigh must be lammps or "
                                      "own, got ") + arg[iarg + 1]);
    } else {
      error->all(FLERR, std::string("Illegal pair_style lucy command: unknown keyword ") +
                            arg[iarg] + " (" + usage + ")");
    }
  }

  cut_global = h;
  neigh_own = own;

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

/* ----------------------------------------------------------------------
   per-atom energy and virial (Pair's), the kernels' scratch, the own list
------------------------------------------------------------------------- */

double PairLucy::memory_usage()
{
  double bytes = Pair::memory_usage();
  bytes += 2.0 * maxpairbuf * sizeof(double);
  if (ownlist) bytes += ownlist->memory_usage();
  return bytes;
}
