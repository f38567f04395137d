/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal, compute fourier/modes), built against the
   29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   registration of the LUCY plugin's styles.

   Two entry points:
   - lammpsplugin_init(): the standard one, for `plugin load` in a LAMMPS
     built with the PLUGIN package;
   - lucy_register(): a plain C function for LAMMPS builds without the
     PLUGIN package (Debian's): it inserts the creators into the style maps
     of a running LAMMPS instance.  build/lucyplugin.lmp and the Python
     loader call it.
------------------------------------------------------------------------- */

#include "lammpsplugin.h"

#include "compute_fourier_modes.h"
#include "fix_reflect_internal.h"
#include "force.h"
#include "lammps.h"
#include "modify.h"
#include "pair_lucy.h"

// LAMMPS_VERSION comes from the build (CMakeLists.txt): liblammps-dev has no version.h

using namespace LAMMPS_NS;

static const char *const LUCY_AUTHOR = "lucy-kappa developers";

static Pair *lucy_pair_creator(LAMMPS *lmp)
{
  return new PairLucy(lmp);
}

static Fix *reflect_internal_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixReflectInternal(lmp, argc, argv);
}

static Compute *fourier_modes_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new ComputeFourierModes(lmp, argc, argv);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  lammpsplugin_t plugin;
  lammpsplugin_regfunc register_plugin = (lammpsplugin_regfunc) regfunc;

  plugin.version = LAMMPS_VERSION;
  plugin.style = "pair";
  plugin.name = "lucy";
  plugin.info = "Lucy kernel pair style v1.0";
  plugin.author = LUCY_AUTHOR;
  plugin.creator.v1 = (lammpsplugin_factory1 *) &lucy_pair_creator;
  plugin.handle = handle;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "reflect/internal";
  plugin.info = "Internal reflecting walls fix style v1.0";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &reflect_internal_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "compute";
  plugin.name = "fourier/modes";
  plugin.info = "Fourier modes of density and currents compute style v1.0";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &fourier_modes_creator;
  (*register_plugin)(&plugin, lmp);
}

extern "C" void lucy_register(void *lmp_handle)
{
  auto lmp = (LAMMPS *) lmp_handle;
  (*lmp->force->pair_map)["lucy"] = &lucy_pair_creator;
  (*lmp->modify->fix_map)["reflect/internal"] = &reflect_internal_creator;
  (*lmp->modify->compute_map)["fourier/modes"] = &fourier_modes_creator;
}
