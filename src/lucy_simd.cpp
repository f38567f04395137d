/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

#include "lucy_simd.h"

#include <cstdlib>
#include <cstring>

using namespace LAMMPS_NS;

namespace {
const char *const NAMES[] = {"generic", "avx2", "avx512"};

// the highest level LUCY_SIMD allows: unset, all of them; an unknown name, the
// generic one (pair_style lucy's init_style() then stops the run with an error)
LucySIMD::Level cap()
{
  const char *requested = getenv("LUCY_SIMD");
  if (!requested || strcmp(requested, "avx512") == 0) return LucySIMD::AVX512;
  if (strcmp(requested, "avx2") == 0) return LucySIMD::AVX2;
  return LucySIMD::GENERIC;
}

LucySIMD::Level choose()
{
  const LucySIMD::Level allowed = cap();
#if defined(__x86_64__)
  __builtin_cpu_init();
  if (allowed >= LucySIMD::AVX512 && __builtin_cpu_supports("avx512f") &&
      __builtin_cpu_supports("avx512vl"))
    return LucySIMD::AVX512;
  if (allowed >= LucySIMD::AVX2 && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    return LucySIMD::AVX2;
#else
  (void) allowed;
#endif
  return LucySIMD::GENERIC;
}

// the documented moment of the choice is the loading of the plugin: this
// initializer runs then, and every later call of level() returns its result
const LucySIMD::Level loaded = LucySIMD::level();
}    // namespace

/* ---------------------------------------------------------------------- */

LucySIMD::Level LucySIMD::level()
{
  static const Level chosen = choose();
  return chosen;
}

/* ---------------------------------------------------------------------- */

const char *LucySIMD::name(Level level)
{
  return NAMES[level];
}

/* ---------------------------------------------------------------------- */

bool LucySIMD::known(const char *requested)
{
  if (!requested) return true;
  for (const char *name : NAMES)
    if (strcmp(requested, name) == 0) return true;
  return false;
}
