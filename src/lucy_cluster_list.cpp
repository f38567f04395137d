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
// so slightly wide columns make squarer clusters: at 1.4, the Lucy fluid (h = 3, density 1)
// lists about 8 % fewer cluster pairs than at 1 (docs/performance.md)
constexpr double COLUMN_WIDTH = 1.4;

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

bool LucyClusterList::build(const double *x, int nlocal, int nall, int newton, double cutneigh,
                            double cutforce, double rprune)
{
  valid = false;
  built_nlocal = nlocal;
  built_nall = nall;
  cutforce_ = cutforce;
  rprune_ = rprune;

  // bounding box of the atoms

  double lo[2] = {0.0, 0.0}, hi[2] = {0.0, 0.0};
  if (nall > 0)
    for (int d = 0; d < 2; d++) lo[d] = hi[d] = x[d];
  for (int a = 0; a < nall; a++)
    for (int d = 0; d < 2; d++) {
      const double v = x[3 * a + d];
      lo[d] = v < lo[d] ? v : lo[d];
      hi[d] = v > hi[d] ? v : hi[d];
    }
  for (int d = 0; d < 2; d++)
    if (!std::isfinite(lo[d]) || !std::isfinite(hi[d])) return false;

  // columns along x, at most one per atom, COLUMN_WIDTH times as wide as a square of 4 atoms
  // at the mean density

  double width =
      COLUMN_WIDTH * std::sqrt(CL * (hi[0] - lo[0]) * (hi[1] - lo[1]) / (nall > 0 ? nall : 1));
  if (!(width > 0.0) || !std::isfinite(width)) width = cutneigh;
  const double winv = 1.0 / width;
  const double span = (hi[0] - lo[0]) * winv;
  const int ncol = span < nall ? static_cast<int>(span) + 1 : (nall > 0 ? nall : 1);

  // the atoms by column (x monotonic across columns), by y within a column: a counting sort
  // by (column, y bin), about one atom per bin, then each bin by y (and index) on its own

  auto bin = [](double t, int nbin) {
    if (!(t > 0.0)) return 0;
    return t >= nbin - 1 ? nbin - 1 : static_cast<int>(t);
  };
  const int nybin = nall / ncol > 1 ? nall / ncol : 1;
  const double ybinv = hi[1] > lo[1] ? nybin / (hi[1] - lo[1]) : 0.0;
  const int ncell = ncol * nybin;
  cell_end.assign(ncell, 0);
  atom_cell.resize(nall);
  for (int a = 0; a < nall; a++) {
    const int cell =
        bin((x[3 * a] - lo[0]) * winv, ncol) * nybin + bin((x[3 * a + 1] - lo[1]) * ybinv, nybin);
    atom_cell[a] = cell;
    cell_end[cell]++;
  }
  for (int cell = 0, sum = 0; cell < ncell; cell++) {
    sum += cell_end[cell];
    cell_end[cell] = sum - cell_end[cell];    // for now the cell's first place
  }
  order.resize(nall);
  for (int a = 0; a < nall; a++) order[cell_end[atom_cell[a]]++] = a;
  auto below = [x](int a, int b) {
    const double ya = x[3 * a + 1], yb = x[3 * b + 1];
    return ya < yb || (ya == yb && a < b);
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

  auto column_end = [&](int c) {
    return cell_end[c * nybin + nybin - 1];
  };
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

  // where each atom's x lies in xy (its y CL further)

  place.resize(nall);
  for (int s = 0; s < CL * nclusters; s++)
    if (valid_slots[s / CL] >> (s % CL) & 1u) place[slot_atom[s]] = 8 * (s / CL) + s % CL;
  xy.resize(8 * (size_t) nclusters);
  fxy.resize(8 * (size_t) nclusters);
  positions(x);
  bounding_boxes();

  // the outer list: pairs of clusters I <= J (column by column, y upward) whose boxes lie
  // within the neighbor cutoff (slightly longer: no pair is lost to rounding)

  const double reach = cutneigh * (1.0 + 1e-9);
  const double reachsq = reach * reach;
  col_xlo.assign(ncol, HUGE_VAL);
  col_xhi.assign(ncol, -HUGE_VAL);
  for (int c = 0; c < ncol; c++)
    for (int cl = col_start[c]; cl < col_start[c + 1]; cl++) {
      col_xlo[c] = std::min(col_xlo[c], box[4 * cl]);
      col_xhi[c] = std::max(col_xhi[c], box[4 * cl + 1]);
    }
  const unsigned diagonal = diagonal_mask();

  // newton_pair: the 16 bits "slot k ^ r of J lies above slot k of I" (higher y, or equal y
  // and higher x, or the same position and a higher atom index), the processor-independent
  // rule that decides which side computes a pair of an owned atom and a ghost
  const double *const pos = xy.data();
  auto above = [&](int I, int J) {
    unsigned bits = 0;
    for (int r = 0; r < CL; r++)
      for (int k = 0; k < CL; k++) {
        const int q = k ^ r;
        const double xa = pos[8 * I + k], ya = pos[8 * I + CL + k];
        const double xb = pos[8 * J + q], yb = pos[8 * J + CL + q];
        const int a = slot_atom[CL * I + k], b = slot_atom[CL * J + q];
        const unsigned up = (yb > ya) | ((yb == ya) & ((xb > xa) | ((xb == xa) & (b > a))));
        bits |= up << (4 * r + k);
      }
    return bits;
  };

  // the candidates of a column are written in turn, each over the last one unless kept
  // (branch-free); outer_j and outer_mask only grow, outer_start[nclusters] counts the list
  const double *const bx = box.data();
  const uint8_t *const valid_of = valid_slots.data(), *const owned_of = owned_slots.data();
  // per cluster as a j-cluster: its real slots (low 16 bits) and owned slots (high 16)
  j_slots.resize(nclusters);
  for (int c = 0; c < nclusters; c++) j_slots[c] = as_j(valid_of[c]) | as_j(owned_of[c]) << 16;
  const uint32_t *const slots_j = j_slots.data();
  const int *const col = col_start.data();
  outer_start.resize(nclusters + 1);
  col_first.resize(ncol);
  int n = 0;
  for (int c = 0; c < ncol; c++) {
    // per later column within reach, the first cluster not below the current I's box minus
    // the reach: it only moves up the column as I moves up column c (y is sorted)
    for (int cj = c + 1; cj < ncol; cj++) {
      if (col[cj] == col[cj + 1]) continue;
      if (col_xlo[cj] - col_xhi[c] > reach) break;
      col_first[cj] = col[cj];
    }
    for (int I = col[c]; I < col[c + 1]; I++) {
      outer_start[I] = n;
      const double *bi = bx + 4 * I;
      const double ybottom = bi[2] - reach;
      const unsigned vi = as_i(valid_of[I]), oi = as_i(owned_of[I]);
      for (int cj = c; cj < ncol; cj++) {
        if (col[cj] == col[cj + 1]) continue;
        if (col_xlo[cj] - bi[1] > reach) break;
        int J = I;
        double yreach = reach;
        if (cj != c) {
          int &first = col_first[cj];
          while (first < col[cj + 1] && bx[4 * first + 3] < ybottom) first++;
          J = first;
          // a column gx away in x holds candidates only within sqrt(reach^2 - gx^2) in y
          // (slightly more: the box test below decides)
          const double gx = col_xlo[cj] - bi[1];
          if (gx > 0.0) yreach = std::sqrt(reachsq - gx * gx) * (1.0 + 1e-9);
          while (J < col[cj + 1] && bx[4 * J + 3] < bi[2] - yreach) J++;
        }
        if (outer_j.size() < (size_t) (n + col[cj + 1] - J)) {
          outer_j.resize(2 * (size_t) (n + col[cj + 1] - J));
          outer_mask.resize(outer_j.size());
        }
        int *const js = outer_j.data();
        uint16_t *const masks = outer_mask.data();
        for (; J < col[cj + 1] && bx[4 * J + 2] <= bi[3] + yreach; J++) {
          const double *bj = bx + 4 * J;
          const double gx = std::max(0.0, std::max(bj[0] - bi[1], bi[0] - bj[1]));
          const double gy = std::max(0.0, std::max(bj[2] - bi[3], bi[2] - bj[3]));
          const unsigned vj = slots_j[J] & 0xffffu, oj = slots_j[J] >> 16;
          // nothing of two ghost clusters or of boxes beyond the reach
          const unsigned within = 0u - (unsigned) (gx * gx + gy * gy <= reachsq);
          unsigned m = within & vi & vj & (oi | oj);
          if (J == I) m &= diagonal;
          // an owned atom with a ghost (newton_pair): only where the ghost lies above it;
          // all of J does where the boxes do not overlap in y, none where J lies below
          const unsigned mixed = newton ? m & (oi ^ oj) : 0u;
          unsigned up = bj[2] > bi[3] ? 0xffffu : 0u;
          if (mixed && !(bj[2] > bi[3]) && !(bj[3] < bi[2])) up = above(I, J);
          m &= ~mixed | (oi & up) | (oj & ~up);
          js[n] = J;
          masks[n] = (uint16_t) m;
          n += m != 0;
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
   each cluster's bounding box (xlo, xhi, ylo, yhi) over its atoms (a padding
   slot repeats the real slot 0)
------------------------------------------------------------------------- */

void LucyClusterList::bounding_boxes()
{
  box.resize(4 * (size_t) nclusters);
  for (int c = 0; c < nclusters; c++) {
    const double *px = &xy[8 * c], *py = px + CL;
    double b[4] = {px[0], px[0], py[0], py[0]};
    for (int k = 1; k < CL; k++) {
      b[0] = std::min(b[0], px[k]);
      b[1] = std::max(b[1], px[k]);
      b[2] = std::min(b[2], py[k]);
      b[3] = std::max(b[3], py[k]);
    }
    for (int d = 0; d < 4; d++) box[4 * c + d] = b[d];
  }
}

/* ----------------------------------------------------------------------
   the inner list from the outer one at the current positions (and their
   bounding boxes): the pairs whose boxes lie within the force cutoff + rprune
------------------------------------------------------------------------- */

void LucyClusterList::prune()
{
  xy_pruned = xy;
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
    const double *bi = bx + 4 * I;
    const int before = n;
    // branch-free: every pair is written, the count advances past the kept ones
    for (int e = outer_start[I]; e < outer_start[I + 1]; e++) {
      const double *bj = bx + 4 * outer[e];
      const double gx = std::max(0.0, std::max(bj[0] - bi[1], bi[0] - bj[1]));
      const double gy = std::max(0.0, std::max(bj[2] - bi[3], bi[2] - bj[3]));
      js[n] = outer[e];
      masks[n] = outer_masks[e];
      n += gx * gx + gy * gy <= reachsq;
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
  const double *const old = xy_pruned.data();
  double *const now = xy.data();
  double movedsq = 0.0;
  for (int c = 0; c < nclusters; c++)
    for (int k = 0; k < CL; k++) {
      const double *xa = &x[3 * slot_atom[CL * c + k]];
      now[8 * c + k] = xa[0];
      now[8 * c + CL + k] = xa[1];
      const double dx = xa[0] - old[8 * c + k];
      const double dy = xa[1] - old[8 * c + CL + k];
      const double dsq = dx * dx + dy * dy;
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
      xy[8 * c + k] = xa[0];
      xy[8 * c + CL + k] = xa[1];
    }
}

/* ---------------------------------------------------------------------- */

void LucyClusterList::add_forces(double *f) const
{
  for (int a = 0; a < nback; a++) {
    f[3 * a] += fxy[place[a]];
    f[3 * a + 1] += fxy[place[a] + CL];
  }
}

/* ----------------------------------------------------------------------
   Pair::ev_tally()'s split: half of a pair to each atom that keeps it (both
   with newton_pair, ghosts included; with it off, the owned ones, as each
   processor computes an owned-ghost pair), so the global sums are those of
   these atoms.  0.5 times a sum is the sum of the halves exactly.
------------------------------------------------------------------------- */

void LucyClusterList::tally(double *eng, double *virial, double *eatom, double **vatom) const
{
  double esum = 0.0, vxxsum = 0.0, vyysum = 0.0, vxysum = 0.0;
  for (int a = 0; a < nback; a++) {
    const int at = place[a];
    const double e = 0.5 * eng_vxy[at], vxy = 0.5 * eng_vxy[at + CL];
    const double vxx = 0.5 * vxx_vyy[at], vyy = 0.5 * vxx_vyy[at + CL];
    if (eatom) eatom[a] += e;
    if (vatom) {
      vatom[a][0] += vxx;
      vatom[a][1] += vyy;
      vatom[a][3] += vxy;
    }
    esum += e;
    vxxsum += vxx;
    vyysum += vyy;
    vxysum += vxy;
  }
  if (eng) *eng += esum;
  if (virial) {
    virial[0] += vxxsum;
    virial[1] += vyysum;
    virial[3] += vxysum;
  }
}

/* ---------------------------------------------------------------------- */

double LucyClusterList::memory_usage() const
{
  double bytes = 0.0;
  bytes += (double) (xy.capacity() + fxy.capacity() + xy_pruned.capacity() + box.capacity()) *
      sizeof(double);
  bytes += (double) (eng_vxy.capacity() + vxx_vyy.capacity()) * sizeof(double);
  bytes += (double) (ci.capacity() + start.capacity() + jc.capacity()) * sizeof(int);
  bytes += (double) (outer_start.capacity() + outer_j.capacity()) * sizeof(int);
  bytes += (double) (mask.capacity() + outer_mask.capacity()) * sizeof(uint16_t);
  bytes += (double) (col_xlo.capacity() + col_xhi.capacity()) * sizeof(double);
  bytes += (double) (slot_atom.capacity() + place.capacity() + col_start.capacity() +
                     col_first.capacity() + order.capacity() + cell_end.capacity() +
                     atom_cell.capacity()) *
      sizeof(int);
  bytes += (double) (valid_slots.capacity() + owned_slots.capacity());
  bytes += (double) j_slots.capacity() * sizeof(uint32_t);
  return bytes;
}
