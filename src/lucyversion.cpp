/* ----------------------------------------------------------------------
   lucy-kappa - the LUCY plugin for LAMMPS (pair_style lucy,
   fix reflect/internal), built against the 29 Sep 2021 API

   Copyright (C) the lucy-kappa developers.  This software is distributed
   under the GNU General Public License, version 2 or later, as LAMMPS.

   See the LICENSE file in the top-level lucy-kappa directory.
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   which LAMMPS the LUCY plugin was built for, and which runs.

   Uses only LAMMPS's C library interface (library.h), whose functions and
   signatures are the same in every LAMMPS version, so this module loads
   where lucyplugin.so itself cannot (built for another LAMMPS):
   - lammpsplugin_init(): `plugin load lucyversion.so` defines the string
     variable lucy_lammps_version, the running LAMMPS's version as YYYYMMDD,
     for build/lucyplugin.lmp to compare with the build's;
   - lucy_built_for(): the version (YYYYMMDD) of the LAMMPS the plugin in
     the same build folder was compiled against, for the Python loader.
   It registers no styles.
------------------------------------------------------------------------- */

#include "library.h"

#include <string>

extern "C" int lucy_built_for()
{
  return LUCY_LAMMPS_VERSION_ID;
}

extern "C" void lammpsplugin_init(void *lmp, void *, void *)
{
  const std::string command =
      "variable lucy_lammps_version string " + std::to_string(lammps_version(lmp));
  lammps_command(lmp, command.c_str());
}
