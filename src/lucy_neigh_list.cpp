/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

#include "lucy_neigh_list.h"

#include "lucy_simd.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

using namespace LAMMPS_NS;

/* ----------------------------------------------------------------------
   neighbors of atom i (at xi, yi, zi) among the n (a multiple of 8)
   candidates of a cell, written to out (which has room for n + 8);
   their number.  MODE: newton on (j above i) or off (j > i).
------------------------------------------------------------------------- */

namespace {
enum { HALF_NEWTON, HALF_NEWTOFF };

template <int DIM, int ONETYPE, int MODE>
inline int scan_generic(const double *bx, const double *by, const double *bz, const int *bj,
                        const int *btype, int n, int nmixed, double xi, double yi, double zi, int i,
                        double cutsq, const double *cutsqi, int *out)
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

typedef int (*ScanOneType)(const double *, const double *, const double *, const int *, int, int,
                           double, double, double, int, double, int *);

template <int DIM, int MODE>
int scan_onetype_generic(const double *bx, const double *by, const double *bz, const int *bj, int n,
                         int nmixed, double xi, double yi, double zi, int i, double cutsq, int *out)
{
  return scan_generic<DIM, 1, MODE>(bx, by, bz, bj, nullptr, n, nmixed, xi, yi, zi, i, cutsq,
                                    nullptr, out);
}

#if defined(__x86_64__)
// 8 candidates at a time: the accepted indices compressed into the low lanes
// and stored as a whole (the 8 - popcount lanes beyond are overwritten later)
template <int DIM, int MODE>
__attribute__((target("avx512f,avx512vl"))) int
scan_onetype_avx512(const double *bx, const double *by, const double *bz, const int *bj, int n, int,
                    double xi, double yi, double zi, int i, double cutsq, int *out)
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
      __mmask8 up =
          _mm512_cmp_pd_mask(yj, vyi, _CMP_GT_OQ) | (_mm512_cmp_pd_mask(yj, vyi, _CMP_EQ_OQ) & xup);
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

// the scan of the one-type case: the AVX-512 one where the 2d kernel is the AVX-512
// one (LUCY_SIMD rules both), the plain one elsewhere
template <int DIM, int NEWTON> ScanOneType select_scan()
{
  constexpr int MODE = NEWTON ? HALF_NEWTON : HALF_NEWTOFF;
#if defined(__x86_64__)
  if (LucySIMD::level() == LucySIMD::AVX512) return &scan_onetype_avx512<DIM, MODE>;
#endif
  return &scan_onetype_generic<DIM, MODE>;
}
}    // namespace

/* ---------------------------------------------------------------------- */

bool LucyNeighList::build(const double *x, const int *type, int nlocal, int nall, int dimension,
                          int newton, int ntypes, double cutmax, double *const *cutneighsq,
                          double binsize_user)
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

  if (!bin_atoms(x, type, nall, dimension, newton, cutmax, binsize_user)) return false;

  const double cutsq = cutneighsq[1][1];
  const bool onetype = ntypes == 1;
  if (dimension == 2) {
    if (newton) {
      if (onetype)
        build_lists<2, 1, 1>(nlocal, cutsq, cutneighsq);
      else
        build_lists<2, 1, 0>(nlocal, cutsq, cutneighsq);
    } else {
      if (onetype)
        build_lists<2, 0, 1>(nlocal, cutsq, cutneighsq);
      else
        build_lists<2, 0, 0>(nlocal, cutsq, cutneighsq);
    }
  } else {
    if (newton) {
      if (onetype)
        build_lists<3, 1, 1>(nlocal, cutsq, cutneighsq);
      else
        build_lists<3, 1, 0>(nlocal, cutsq, cutneighsq);
    } else {
      if (onetype)
        build_lists<3, 0, 1>(nlocal, cutsq, cutneighsq);
      else
        build_lists<3, 0, 0>(nlocal, cutsq, cutneighsq);
    }
  }
  valid = true;
  return true;
}

/* ----------------------------------------------------------------------
   the cells over the bounding box of the owned and ghost atoms, their
   stencil, and the atoms sorted into them; false if a coordinate is not
   finite
------------------------------------------------------------------------- */

bool LucyNeighList::bin_atoms(const double *x, const int *type, int nall, int dim, int newton,
                              double cutmax, double binsize_user)
{
  // bounding box of the owned and ghost atoms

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
  const ScanOneType scan_onetype = select_scan<DIM, NEWTON>();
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
            m = scan_onetype(bx.data(), by.data(), bz.data(), bj.data(), npad, nmixed, sx[p], sy[p],
                             sz[p], i, cutsq, out);
          else if (NEWTON)
            m = scan_generic<DIM, 0, HALF_NEWTON>(bx.data(), by.data(), bz.data(), bj.data(),
                                                  btype.data(), npad, nmixed, sx[p], sy[p], sz[p],
                                                  i, cutsq, cutneighsq[stype[p]], out);
          else
            m = scan_generic<DIM, 0, HALF_NEWTOFF>(bx.data(), by.data(), bz.data(), bj.data(),
                                                   btype.data(), npad, npad, sx[p], sy[p], sz[p], i,
                                                   cutsq, cutneighsq[stype[p]], out);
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
