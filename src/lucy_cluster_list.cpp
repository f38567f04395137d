/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

#include "lucy_cluster_list.h"

#include <algorithm>
#include <cmath>
#include <utility>

using namespace LAMMPS_NS;

namespace {
constexpr int CL = LucyClusterList::CLUSTER;

// a cluster's 4 atoms span less of their column's width (in x) than of its length (in y),
// so slightly wide columns make squarer clusters: at 1.4, the 2d Lucy fluid (h = 3, density
// 1) lists about 8 % fewer cluster pairs than at 1 (docs/performance.md); in 3d the columns
// are as wide as a cube of 4 atoms times COLUMN_WIDTH_3D (measured: docs/performance.md)
constexpr double COLUMN_WIDTH = 1.4;
constexpr double COLUMN_WIDTH_3D = 1.0;

// a cluster's 4-bit slot mask m as the 16 bits of the kernel's order (bit 4 r + k: slot k of
// the i-cluster, slot k ^ r of the j-cluster): for the i-cluster bit k of m, for the
// j-cluster bit k ^ r
inline unsigned as_i(unsigned m)
{
  return m * 0x1111u;
}

struct AsJ {
  unsigned bits[16];
  AsJ() : bits()
  {
    for (unsigned m = 0; m < 16; m++)
      for (int r = 0; r < CL; r++)
        for (int k = 0; k < CL; k++)
          if (m & (1u << (k ^ r))) bits[m] |= 1u << (4 * r + k);
  }
};
const AsJ AS_J;

inline unsigned as_j(unsigned m)
{
  return AS_J.bits[m];
}

// a cluster with itself: each pair of two different slots once (k < k ^ r)
unsigned diagonal_mask()
{
  unsigned bits = 0;
  for (int r = 0; r < CL; r++)
    for (int k = 0; k < CL; k++)
      if (k < (k ^ r)) bits |= 1u << (4 * r + k);
  return bits;
}
}    // namespace

/* ----------------------------------------------------------------------
   clusters of the owned and ghost atoms, the outer list, the first pruning
------------------------------------------------------------------------- */

bool LucyClusterList::build(const double *x, int nlocal, int nall, int dimension, int newton,
                            double cutneigh, double cutforce, double rprune)
{
  valid = false;
  built_nlocal = nlocal;
  built_nall = nall;
  dim = dimension;
  stride = CL * dim;
  nev = dim == 2 ? 4 : 7;
  cutforce_ = cutforce;
  rprune_ = rprune;
  const int zs = dim - 1;    // the sort coordinate within a column: y in 2d, z in 3d
  const int bs = 2 * dim;    // a bounding box's values

  // bounding box of the atoms

  double lo[3] = {0.0, 0.0, 0.0}, hi[3] = {0.0, 0.0, 0.0};
  if (nall > 0)
    for (int d = 0; d < dim; d++) lo[d] = hi[d] = x[d];
  for (int a = 0; a < nall; a++)
    for (int d = 0; d < dim; d++) {
      const double v = x[3 * a + d];
      lo[d] = v < lo[d] ? v : lo[d];
      hi[d] = v > hi[d] ? v : hi[d];
    }
  for (int d = 0; d < dim; d++)
    if (!std::isfinite(lo[d]) || !std::isfinite(hi[d])) return false;

  // columns along x (2d) or over x and y (3d), at most one per atom, COLUMN_WIDTH times as
  // wide as a square of 4 atoms at the mean density (3d: COLUMN_WIDTH_3D times a cube's)

  const double per_atom = nall > 0 ? 1.0 / nall : 1.0;
  double width = dim == 2
      ? COLUMN_WIDTH * std::sqrt(CL * (hi[0] - lo[0]) * (hi[1] - lo[1]) * per_atom)
      : COLUMN_WIDTH_3D *
          std::cbrt(CL * (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]) * per_atom);
  if (!(width > 0.0) || !std::isfinite(width)) width = cutneigh;
  const double winv = 1.0 / width;
  auto columns_along = [&](int d) {
    const double span = (hi[d] - lo[d]) * winv;
    return span < nall ? static_cast<int>(span) + 1 : (nall > 0 ? nall : 1);
  };
  ncx = columns_along(0);
  ncy = dim == 2 ? 1 : columns_along(1);
  if ((double) ncx * ncy > (nall > 0 ? nall : 1)) ncy = std::max(1, (nall > 0 ? nall : 1) / ncx);
  const int ncol = ncx * ncy;

  // the atoms by column (x, then y in 3d, monotonic across columns), by the sort coordinate
  // within a column: a counting sort by (column, bin), about one atom per bin, then each bin
  // by that coordinate (and index) on its own

  auto bin = [](double t, int nbin) {
    if (!(t > 0.0)) return 0;
    return t >= nbin - 1 ? nbin - 1 : static_cast<int>(t);
  };
  const int nzbin = nall / ncol > 1 ? nall / ncol : 1;
  const double zbinv = hi[zs] > lo[zs] ? nzbin / (hi[zs] - lo[zs]) : 0.0;
  const int ncell = ncol * nzbin;
  cell_end.assign(ncell, 0);
  atom_cell.resize(nall);
  for (int a = 0; a < nall; a++) {
    int column = bin((x[3 * a] - lo[0]) * winv, ncx);
    if (dim == 3) column = column * ncy + bin((x[3 * a + 1] - lo[1]) * winv, ncy);
    const int cell = column * nzbin + bin((x[3 * a + zs] - lo[zs]) * zbinv, nzbin);
    atom_cell[a] = cell;
    cell_end[cell]++;
  }
  for (int cell = 0, sum = 0; cell < ncell; cell++) {
    sum += cell_end[cell];
    cell_end[cell] = sum - cell_end[cell];    // for now the cell's first place
  }
  order.resize(nall);
  for (int a = 0; a < nall; a++) order[cell_end[atom_cell[a]]++] = a;
  auto below = [x, zs](int a, int b) {
    const double za = x[3 * a + zs], zb = x[3 * b + zs];
    return za < zb || (za == zb && a < b);
  };
  for (int cell = 0, first = 0; cell < ncell; first = cell_end[cell++]) {
    int *const begin = order.data() + first, *const end = order.data() + cell_end[cell];
    if (end - begin > 16) {
      std::sort(begin, end, below);
    } else {
      for (int *p = begin + 1; p < end; p++)
        for (int *q = p; q > begin && below(q[0], q[-1]); q--) std::swap(q[0], q[-1]);
    }
  }

  // clusters: each column's atoms 4 at a time; a padding slot repeats its cluster's first
  // atom (its pairs are masked out, so it adds exactly zero to that atom)

  auto column_end = [&](int c) { return cell_end[c * nzbin + nzbin - 1]; };
  col_start.assign(ncol + 1, 0);
  for (int c = 0, first = 0; c < ncol; first = column_end(c++))
    col_start[c + 1] = col_start[c] + (column_end(c) - first + CL - 1) / CL;
  nclusters = col_start[ncol];
  slot_atom.resize((size_t) CL * nclusters);
  valid_slots.resize(nclusters);
  owned_slots.resize(nclusters);
  for (int c = 0, first = 0; c < ncol; first = column_end(c++))
    for (int p = first, cl = col_start[c]; p < column_end(c); p += CL, cl++) {
      unsigned v = 0, o = 0;
      for (int k = 0; k < CL; k++) {
        const bool real = p + k < column_end(c);
        const int a = order[real ? p + k : p];
        slot_atom[CL * cl + k] = a;
        v |= (unsigned) real << k;
        o |= (unsigned) (real && a < nlocal) << k;
      }
      valid_slots[cl] = (uint8_t) v;
      owned_slots[cl] = (uint8_t) o;
    }

  // where each atom's x lies in xyz (its y CL further, its z 2 CL)

  place.resize(nall);
  for (int s = 0; s < CL * nclusters; s++)
    if (valid_slots[s / CL] >> (s % CL) & 1u) place[slot_atom[s]] = stride * (s / CL) + s % CL;
  xyz.resize(stride * (size_t) nclusters);
  fxyz.resize(stride * (size_t) nclusters);
  positions(x);
  bounding_boxes();

  // the outer list: pairs of clusters I <= J (column by column, upward in the sort
  // coordinate) whose boxes lie within the neighbor cutoff (slightly longer: no pair is lost
  // to rounding)

  const double reach = cutneigh * (1.0 + 1e-9);
  const double reachsq = reach * reach;
  col_box.assign((size_t) 4 * ncol, 0.0);
  for (int c = 0; c < ncol; c++) {
    double *const cb = &col_box[4 * c];
    cb[0] = cb[2] = HUGE_VAL;
    cb[1] = cb[3] = -HUGE_VAL;
    for (int cl = col_start[c]; cl < col_start[c + 1]; cl++)
      for (int d = 0; d < dim - 1; d++) {
        cb[2 * d] = std::min(cb[2 * d], box[bs * cl + 2 * d]);
        cb[2 * d + 1] = std::max(cb[2 * d + 1], box[bs * cl + 2 * d + 1]);
      }
  }
  const unsigned diagonal = diagonal_mask();

  // newton_pair: the 16 bits "slot k ^ r of J lies above slot k of I" (higher z, or equal z
  // and higher y, or equal z and y and higher x, or the same position and a higher atom
  // index; 2d: z equal), the processor-independent rule that decides which side computes a
  // pair of an owned atom and a ghost
  const double *const pos = xyz.data();
  auto above = [&](int I, int J) {
    unsigned bits = 0;
    for (int r = 0; r < CL; r++)
      for (int k = 0; k < CL; k++) {
        const int q = k ^ r;
        const double *const pa = pos + stride * I + k, *const pb = pos + stride * J + q;
        const int a = slot_atom[CL * I + k], b = slot_atom[CL * J + q];
        unsigned up = (pb[0] > pa[0]) | ((pb[0] == pa[0]) & (b > a));
        for (int d = 1; d < dim; d++) {
          const double ua = pa[CL * d], ub = pb[CL * d];
          up = (ub > ua) | ((ub == ua) & up);
        }
        bits |= up << (4 * r + k);
      }
    return bits;
  };

  // the candidates are written in turn, each over the last one unless kept (branch-free);
  // outer_j and outer_mask only grow, outer_start[nclusters] counts the list
  const double *const bx = box.data();
  const uint8_t *const valid_of = valid_slots.data(), *const owned_of = owned_slots.data();
  // per cluster as a j-cluster: its real slots (low 16 bits) and owned slots (high 16)
  j_slots.resize(nclusters);
  for (int c = 0; c < nclusters; c++) j_slots[c] = as_j(valid_of[c]) | as_j(owned_of[c]) << 16;
  const uint32_t *const slots_j = j_slots.data();
  const int *const col = col_start.data();
  outer_start.resize(nclusters + 1);
  int n = 0;

  // cluster I against the candidates J .. of column cj up to the first J whose box starts
  // more than zreach above I's (the sort coordinate of the boxes rises along a column)
  auto candidates = [&](int I, int J, int cj, double zreach) {
    if (outer_j.size() < (size_t) (n + col[cj + 1] - J)) {
      outer_j.resize(2 * (size_t) (n + col[cj + 1] - J));
      outer_mask.resize(outer_j.size());
    }
    int *const js = outer_j.data();
    uint16_t *const masks = outer_mask.data();
    const double *bi = bx + bs * I;
    const unsigned vi = as_i(valid_of[I]), oi = as_i(owned_of[I]);
    for (; J < col[cj + 1] && bx[bs * J + 2 * zs] <= bi[2 * zs + 1] + zreach; J++) {
      const double *bj = bx + bs * J;
      double gsq = 0.0;
      for (int d = 0; d < dim; d++) {
        const double g = std::max(0.0, std::max(bj[2 * d] - bi[2 * d + 1], bi[2 * d] - bj[2 * d + 1]));
        gsq += g * g;
      }
      const unsigned vj = slots_j[J] & 0xffffu, oj = slots_j[J] >> 16;
      // nothing of two ghost clusters or of boxes beyond the reach
      const unsigned within = 0u - (unsigned) (gsq <= reachsq);
      unsigned m = within & vi & vj & (oi | oj);
      if (J == I) m &= diagonal;
      // an owned atom with a ghost (newton_pair): only where the ghost lies above it;
      // all of J does where the boxes do not overlap in the sort coordinate, none where J
      // lies below
      const double jlo = bj[2 * zs], jhi = bj[2 * zs + 1], ilo = bi[2 * zs], ihi = bi[2 * zs + 1];
      const unsigned mixed = newton ? m & (oi ^ oj) : 0u;
      unsigned up = jlo > ihi ? 0xffffu : 0u;
      if (mixed && !(jlo > ihi) && !(jhi < ilo)) up = above(I, J);
      m &= ~mixed | (oi & up) | (oj & ~up);
      js[n] = J;
      masks[n] = (uint16_t) m;
      n += m != 0;
    }
  };

  if (dim == 2) {
    // per later column within reach, the first cluster not below the current I's box minus
    // the reach: it only moves up the column as I moves up column c (y is sorted)
    col_first.resize(ncol);
    for (int c = 0; c < ncol; c++) {
      for (int cj = c + 1; cj < ncol; cj++) {
        if (col[cj] == col[cj + 1]) continue;
        if (col_box[4 * cj] - col_box[4 * c + 1] > reach) break;
        col_first[cj] = col[cj];
      }
      for (int I = col[c]; I < col[c + 1]; I++) {
        outer_start[I] = n;
        const double *bi = bx + 4 * I;
        const double ybottom = bi[2] - reach;
        for (int cj = c; cj < ncol; cj++) {
          if (col[cj] == col[cj + 1]) continue;
          if (col_box[4 * cj] - bi[1] > reach) break;
          int J = I;
          double yreach = reach;
          if (cj != c) {
            int &first = col_first[cj];
            while (first < col[cj + 1] && bx[4 * first + 3] < ybottom) first++;
            J = first;
            // a column gx away in x holds candidates only within sqrt(reach^2 - gx^2) in y
            // (slightly more: the box test decides)
            const double gx = col_box[4 * cj] - bi[1];
            if (gx > 0.0) yreach = std::sqrt(reachsq - gx * gx) * (1.0 + 1e-9);
            while (J < col[cj + 1] && bx[4 * J + 3] < bi[2] - yreach) J++;
          }
          candidates(I, J, cj, yreach);
        }
      }
    }
  } else {
    // the columns (cx, cy) a column's clusters pair with: itself and the later ones (cx, cy'
    // > cy; cx' > cx) whose x-y extent lies within reach of its own; per I and such column,
    // the candidates within sqrt(reach^2 - g^2) in z of I's box, g its x-y distance from the
    // column's extent, found by bisection (the boxes' z bounds rise along a column)
    for (int c = 0; c < ncol; c++) {
      near_cols.clear();
      const double *const cc = &col_box[4 * c];
      if (col[c] == col[c + 1]) continue;
      const int cx = c / ncy, cy = c % ncy;
      const int dreach = static_cast<int>(reach * winv) + 2;    // columns the reach may span
      for (int ix = cx; ix < std::min(ncx, cx + dreach + 1); ix++)
        for (int iy = std::max(0, cy - dreach); iy < std::min(ncy, cy + dreach + 1); iy++) {
          const int cj = ix * ncy + iy;
          if (cj < c || col[cj] == col[cj + 1]) continue;
          const double *const cb = &col_box[4 * cj];
          const double gx = std::max(0.0, std::max(cb[0] - cc[1], cc[0] - cb[1]));
          const double gy = std::max(0.0, std::max(cb[2] - cc[3], cc[2] - cb[3]));
          if (gx * gx + gy * gy <= reachsq) near_cols.push_back(cj);
        }
      for (int I = col[c]; I < col[c + 1]; I++) {
        outer_start[I] = n;
        const double *bi = bx + 6 * I;
        for (const int cj : near_cols) {
          const double *const cb = &col_box[4 * cj];
          const double gx = std::max(0.0, std::max(cb[0] - bi[1], bi[0] - cb[1]));
          const double gy = std::max(0.0, std::max(cb[2] - bi[3], bi[2] - cb[3]));
          const double gsq = gx * gx + gy * gy;
          if (gsq > reachsq) continue;
          const double zreach = std::sqrt(reachsq - gsq) * (1.0 + 1e-9);
          int J = I;
          if (cj != c) {
            // the first cluster of column cj whose box reaches up to I's minus zreach
            int lo_j = col[cj], hi_j = col[cj + 1];
            while (lo_j < hi_j) {
              const int mid = (lo_j + hi_j) / 2;
              if (bx[6 * mid + 5] < bi[4] - zreach) lo_j = mid + 1; else hi_j = mid;
            }
            J = lo_j;
          }
          candidates(I, J, cj, zreach);
        }
      }
    }
  }
  outer_start[nclusters] = n;

  // the atoms whose forces go back to LAMMPS: the owned ones (and the ghosts with
  // newton_pair, whose forces LAMMPS sends to their owners)

  nback = newton ? nall : nlocal;

  prune();
  valid = true;
  return true;
}

/* ----------------------------------------------------------------------
   each cluster's bounding box (xlo, xhi, ylo, yhi[, zlo, zhi]) over its
   atoms (a padding slot repeats the real slot 0)
------------------------------------------------------------------------- */

void LucyClusterList::bounding_boxes()
{
  const int bs = 2 * dim;
  box.resize(bs * (size_t) nclusters);
  for (int c = 0; c < nclusters; c++)
    for (int d = 0; d < dim; d++) {
      const double *p = &xyz[stride * c + CL * d];
      double blo = p[0], bhi = p[0];
      for (int k = 1; k < CL; k++) {
        blo = std::min(blo, p[k]);
        bhi = std::max(bhi, p[k]);
      }
      box[bs * c + 2 * d] = blo;
      box[bs * c + 2 * d + 1] = bhi;
    }
}

/* ----------------------------------------------------------------------
   the inner list from the outer one at the current positions (and their
   bounding boxes): the pairs whose boxes lie within the force cutoff + rprune
------------------------------------------------------------------------- */

void LucyClusterList::prune()
{
  xyz_pruned = xyz;
  const int bs = 2 * dim;
  const double reach = (cutforce_ + rprune_) * (1.0 + 1e-9);
  const double reachsq = reach * reach;
  jc.resize(outer_start[nclusters]);
  mask.resize(outer_start[nclusters]);
  ci.resize(nclusters);
  start.resize(nclusters + 1);
  const double *const bx = box.data();
  const int *const outer = outer_j.data();
  const uint16_t *const outer_masks = outer_mask.data();
  int *const js = jc.data();
  uint16_t *const masks = mask.data();
  int n = 0, ni = 0;
  for (int I = 0; I < nclusters; I++) {
    const double *bi = bx + bs * I;
    const int before = n;
    // branch-free: every pair is written, the count advances past the kept ones
    for (int e = outer_start[I]; e < outer_start[I + 1]; e++) {
      const double *bj = bx + bs * outer[e];
      double gsq = 0.0;
      for (int d = 0; d < dim; d++) {
        const double g = std::max(0.0, std::max(bj[2 * d] - bi[2 * d + 1], bi[2 * d] - bj[2 * d + 1]));
        gsq += g * g;
      }
      js[n] = outer[e];
      masks[n] = outer_masks[e];
      n += gsq <= reachsq;
    }
    ci[ni] = I;
    start[ni] = before;
    ni += n > before;
  }
  ci.resize(ni);
  start.resize(ni + 1);
  start[ni] = n;
  jc.resize(n);
  mask.resize(n);
}

/* ----------------------------------------------------------------------
   the positions into cluster order; prune again once an atom has moved
   more than rprune / 2 since the last pruning
------------------------------------------------------------------------- */

void LucyClusterList::update(const double *x)
{
  const double *const old = xyz_pruned.data();
  double *const now = xyz.data();
  double movedsq = 0.0;
  for (int c = 0; c < nclusters; c++)
    for (int k = 0; k < CL; k++) {
      const double *xa = &x[3 * slot_atom[CL * c + k]];
      double dsq = 0.0;
      for (int d = 0; d < dim; d++) {
        const int at = stride * c + CL * d + k;
        now[at] = xa[d];
        const double dd = xa[d] - old[at];
        dsq += dd * dd;
      }
      movedsq = dsq > movedsq ? dsq : movedsq;
    }
  if (movedsq > 0.25 * rprune_ * rprune_) {
    bounding_boxes();
    prune();
  }
}

/* ----------------------------------------------------------------------
   the positions into cluster order, slot by slot (a padding slot gets its
   cluster's first atom)
------------------------------------------------------------------------- */

void LucyClusterList::positions(const double *x)
{
  for (int c = 0; c < nclusters; c++)
    for (int k = 0; k < CL; k++) {
      const double *xa = &x[3 * slot_atom[CL * c + k]];
      for (int d = 0; d < dim; d++) xyz[stride * c + CL * d + k] = xa[d];
    }
}

/* ---------------------------------------------------------------------- */

void LucyClusterList::add_forces(double *f) const
{
  for (int a = 0; a < nback; a++)
    for (int d = 0; d < dim; d++) f[3 * a + d] += fxyz[place[a] + CL * d];
}

/* ----------------------------------------------------------------------
   Pair::ev_tally()'s split: half of a pair to each atom that keeps it (both
   with newton_pair, ghosts included; with it off, the owned ones, as each
   processor computes an owned-ghost pair), so the global sums are those of
   these atoms.  0.5 times a sum is the sum of the halves exactly.
------------------------------------------------------------------------- */

void LucyClusterList::tally(double *eng, double *virial, double *eatom, double **vatom) const
{
  // the virial components of ev's blocks 1 .. nev - 1 in LAMMPS's order xx yy zz xy xz yz
  static constexpr int COMPONENT_2D[] = {0, 1, 3};
  static constexpr int COMPONENT_3D[] = {0, 1, 2, 3, 4, 5};
  const int *const component = dim == 2 ? COMPONENT_2D : COMPONENT_3D;
  const int nv = nev - 1;
  const int evstride = CL * nev;
  double esum = 0.0, vsum[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  for (int a = 0; a < nback; a++) {
    const int c = place[a] / stride, k = place[a] % stride;
    const double *const sums = &ev[evstride * c + k];
    const double e = 0.5 * sums[0];
    if (eatom) eatom[a] += e;
    esum += e;
    for (int q = 0; q < nv; q++) {
      const double v = 0.5 * sums[CL * (q + 1)];
      if (vatom) vatom[a][component[q]] += v;
      vsum[q] += v;
    }
  }
  if (eng) *eng += esum;
  if (virial)
    for (int q = 0; q < nv; q++) virial[component[q]] += vsum[q];
}

/* ---------------------------------------------------------------------- */

double LucyClusterList::memory_usage() const
{
  double bytes = 0.0;
  bytes += (double) (xyz.capacity() + fxyz.capacity() + xyz_pruned.capacity() + box.capacity()) *
      sizeof(double);
  bytes += (double) (ev.capacity() + col_box.capacity()) * sizeof(double);
  bytes += (double) (ci.capacity() + start.capacity() + jc.capacity()) * sizeof(int);
  bytes += (double) (outer_start.capacity() + outer_j.capacity()) * sizeof(int);
  bytes += (double) (mask.capacity() + outer_mask.capacity()) * sizeof(uint16_t);
  bytes += (double) (slot_atom.capacity() + place.capacity() + col_start.capacity() +
                     col_first.capacity() + near_cols.capacity() + order.capacity() +
                     cell_end.capacity() + atom_cell.capacity()) * sizeof(int);
  bytes += (double) (valid_slots.capacity() + owned_slots.capacity());
  bytes += (double) j_slots.capacity() * sizeof(uint32_t);
  return bytes;
}
