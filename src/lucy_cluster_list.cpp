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

using namespace LAMMPS_NS;

namespace {
constexpr int CL = LucyClusterList::CLUSTER;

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

  // columns along x about as wide as a cluster is tall (4 atoms at the mean density),
  // at most one per atom

  double width = std::sqrt(CL * (hi[0] - lo[0]) * (hi[1] - lo[1]) / (nall > 0 ? nall : 1));
  if (!(width > 0.0) || !std::isfinite(width)) width = cutneigh;
  const double winv = 1.0 / width;
  const double span = (hi[0] - lo[0]) * winv;
  const int ncol = span < nall ? static_cast<int>(span) + 1 : (nall > 0 ? nall : 1);

  // the atoms by column (x monotonic across columns), by y within a column

  auto column = [&](int a) {
    const double t = (x[3 * a] - lo[0]) * winv;
    if (!(t > 0.0)) return 0;
    return t >= ncol - 1 ? ncol - 1 : static_cast<int>(t);
  };
  count.assign(ncol + 1, 0);
  for (int a = 0; a < nall; a++) count[column(a) + 1]++;
  for (int c = 0; c < ncol; c++) count[c + 1] += count[c];
  order.resize(nall);
  {
    std::vector<int> cursor(count.begin(), count.end() - 1);
    for (int a = 0; a < nall; a++) order[cursor[column(a)]++] = a;
  }
  for (int c = 0; c < ncol; c++)
    std::sort(order.begin() + count[c], order.begin() + count[c + 1], [x](int a, int b) {
      const double ya = x[3 * a + 1], yb = x[3 * b + 1];
      return ya < yb || (ya == yb && a < b);
    });

  // clusters: each column's atoms 4 at a time; a padding slot repeats its cluster's first
  // atom (its pairs are masked out, so it adds exactly zero to that atom)

  col_start.assign(ncol + 1, 0);
  for (int c = 0; c < ncol; c++)
    col_start[c + 1] = col_start[c] + (count[c + 1] - count[c] + CL - 1) / CL;
  nclusters = col_start[ncol];
  slot_atom.resize((size_t) CL * nclusters);
  valid_slots.resize(nclusters);
  std::vector<uint8_t> owned4(nclusters);
  for (int c = 0; c < ncol; c++)
    for (int p = count[c], cl = col_start[c]; p < count[c + 1]; p += CL, cl++) {
      unsigned v = 0, o = 0;
      for (int k = 0; k < CL; k++) {
        const bool real = p + k < count[c + 1];
        const int a = order[real ? p + k : p];
        slot_atom[CL * cl + k] = a;
        v |= (unsigned) real << k;
        o |= (unsigned) (real && a < nlocal) << k;
      }
      valid_slots[cl] = (uint8_t) v;
      owned4[cl] = (uint8_t) o;
    }

  // where each atom's x lies in xy (its y CL further), and the padding slots with the
  // slot they repeat

  place.resize(nall);
  padding.clear();
  for (int s = 0; s < CL * nclusters; s++) {
    const int at = 8 * (s / CL) + s % CL;
    if (valid_slots[s / CL] >> (s % CL) & 1u)
      place[slot_atom[s]] = at;
    else
      padding.push_back({at, 8 * (s / CL)});
  }
  xy.resize(8 * (size_t) nclusters);
  fxy.resize(8 * (size_t) nclusters);
  positions(x);
  bounding_boxes();

  // the outer list: pairs of clusters I <= J (column by column, y upward) whose boxes lie
  // within the neighbor cutoff (slightly longer: no pair is lost to rounding)

  const double reach = cutneigh * (1.0 + 1e-9);
  const double reachsq = reach * reach;
  std::vector<double> colxlo(ncol, HUGE_VAL);
  for (int c = 0; c < ncol; c++)
    for (int cl = col_start[c]; cl < col_start[c + 1]; cl++)
      colxlo[c] = std::min(colxlo[c], box[4 * cl]);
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

  outer_start.assign(nclusters + 1, 0);
  outer_j.clear();
  outer_mask.clear();
  for (int c = 0; c < ncol; c++)
    for (int I = col_start[c]; I < col_start[c + 1]; I++) {
      outer_start[I] = (int) outer_j.size();
      const double *bi = &box[4 * I];
      const unsigned vi = as_i(valid_slots[I]), oi = as_i(owned4[I]);
      for (int cj = c; cj < ncol; cj++) {
        if (col_start[cj] == col_start[cj + 1]) continue;
        if (colxlo[cj] - bi[1] > reach) break;
        // the first cluster of the column not below I's box minus the reach (y is sorted)
        int J = col_start[cj];
        if (cj == c) {
          J = I;
        } else {
          int n = col_start[cj + 1] - J;
          while (n > 0) {
            const int half = n / 2;
            if (box[4 * (J + half) + 3] < bi[2] - reach) {
              J += half + 1;
              n -= half + 1;
            } else {
              n = half;
            }
          }
        }
        for (; J < col_start[cj + 1] && box[4 * J + 2] <= bi[3] + reach; J++) {
          if ((owned4[I] | owned4[J]) == 0) continue;    // two ghost clusters
          const double *bj = &box[4 * J];
          const double gx = std::max(0.0, std::max(bj[0] - bi[1], bi[0] - bj[1]));
          const double gy = std::max(0.0, std::max(bj[2] - bi[3], bi[2] - bj[3]));
          if (gx * gx + gy * gy > reachsq) continue;
          const unsigned vj = as_j(valid_slots[J]), oj = as_j(owned4[J]);
          unsigned m = vi & vj & (oi | oj);
          if (I == J) m &= diagonal;
          if (newton && (m & (oi ^ oj))) {
            // an owned atom with a ghost: only where the ghost lies above it
            const unsigned up = above(I, J);
            m &= ~(oi ^ oj) | (oi & up) | (oj & ~up);
          }
          if (m == 0) continue;
          outer_j.push_back(J);
          outer_mask.push_back((uint16_t) m);
        }
      }
    }
  outer_start[nclusters] = (int) outer_j.size();

  // the atoms whose forces go back to LAMMPS: the owned ones (and the ghosts with
  // newton_pair, whose forces LAMMPS sends to their owners)

  nback = newton ? nall : nlocal;

  prune();
  valid = true;
  return true;
}

/* ----------------------------------------------------------------------
   each cluster's bounding box (xlo, xhi, ylo, yhi) over its real atoms
------------------------------------------------------------------------- */

void LucyClusterList::bounding_boxes()
{
  box.resize(4 * (size_t) nclusters);
  for (int c = 0; c < nclusters; c++) {
    const double *px = &xy[8 * c], *py = px + CL;
    double b[4] = {px[0], px[0], py[0], py[0]};    // slot 0 is always real
    for (int k = 1; k < CL; k++)
      if (valid_slots[c] >> k & 1u) {
        b[0] = std::min(b[0], px[k]);
        b[1] = std::max(b[1], px[k]);
        b[2] = std::min(b[2], py[k]);
        b[3] = std::max(b[3], py[k]);
      }
    for (int d = 0; d < 4; d++) box[4 * c + d] = b[d];
  }
}

/* ----------------------------------------------------------------------
   the inner list from the outer one at the current positions: the pairs
   whose boxes lie within the force cutoff + rprune
------------------------------------------------------------------------- */

void LucyClusterList::prune()
{
  bounding_boxes();
  xy_pruned = xy;
  const double reach = (cutforce_ + rprune_) * (1.0 + 1e-9);
  const double reachsq = reach * reach;
  jc.resize(outer_j.size());
  mask.resize(outer_j.size());
  ci.resize(nclusters);
  start.resize(nclusters + 1);
  int n = 0, ni = 0;
  for (int I = 0; I < nclusters; I++) {
    const double *bi = &box[4 * I];
    const int before = n;
    // branch-free: every pair is written, the count advances past the kept ones
    for (int e = outer_start[I]; e < outer_start[I + 1]; e++) {
      const double *bj = &box[4 * outer_j[e]];
      const double gx = std::max(0.0, std::max(bj[0] - bi[1], bi[0] - bj[1]));
      const double gy = std::max(0.0, std::max(bj[2] - bi[3], bi[2] - bj[3]));
      jc[n] = outer_j[e];
      mask[n] = outer_mask[e];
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
  positions(x);
  double movedsq = 0.0;
  const double *const old = xy_pruned.data();
  const double *const now = xy.data();
  for (int c = 0; c < nclusters; c++)
    for (int k = 0; k < CL; k++) {
      const double dx = now[8 * c + k] - old[8 * c + k];
      const double dy = now[8 * c + CL + k] - old[8 * c + CL + k];
      const double dsq = dx * dx + dy * dy;
      movedsq = dsq > movedsq ? dsq : movedsq;
    }
  if (movedsq > 0.25 * rprune_ * rprune_) prune();
}

/* ---------------------------------------------------------------------- */

void LucyClusterList::positions(const double *x)
{
  const int nall = (int) place.size();
  for (int a = 0; a < nall; a++) {
    xy[place[a]] = x[3 * a];
    xy[place[a] + CL] = x[3 * a + 1];
  }
  for (const auto &p : padding) {
    xy[p.first] = xy[p.second];
    xy[p.first + CL] = xy[p.second + CL];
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
  bytes += (double) padding.capacity() * 2 * sizeof(int);
  bytes += (double) (slot_atom.capacity() + place.capacity() + col_start.capacity() +
                     order.capacity() + count.capacity()) * sizeof(int);
  bytes += (double) valid_slots.capacity();
  return bytes;
}
