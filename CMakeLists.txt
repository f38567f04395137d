# lucy-kappa: the LUCY plugin (pair_style lucy, fix reflect/internal, compute fourier/modes),
# built against an installed LAMMPS as in examples/plugins.  One route for every LAMMPS install
# with headers:
#
#   cmake -B build                                   # the system's LAMMPS (Debian: liblammps-dev)
#   cmake -B build-X -D LAMMPS_ROOT=<prefix>         # any other: a source build's `make install`
#                                                    # prefix, or a virtual environment (or its
#                                                    # site-packages/lammps) holding PyPI's lammps
#   cmake --build build-X
#
# The plugin is built against the MPI that LAMMPS's config names (Open MPI for Debian's); for
# the PyPI package, whose config files are unusable as shipped, against the MPICH of its
# environment (<venv>/bin/mpicxx, PyPI package mpich).
cmake_minimum_required(VERSION 3.16)
project(lucyplugin VERSION 1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

set(LAMMPS_ROOT "" CACHE PATH "install prefix of the LAMMPS to build for (default: the system's)")

# PyPI's lammps package: <root>/liblammps.so.0, <root>/include/lammps and a CMake config in
# <root>/cmake/LAMMPS whose LAMMPS_Targets.cmake takes site-packages for <root> and declares
# <root>/include; find_package() stops on it, so the target is declared here from its layout.
set(_lucy_pip_roots)
if(LAMMPS_ROOT)
  # (a source build's prefix has lib/liblammps.so.0 instead)
  file(GLOB _lucy_pip_roots "${LAMMPS_ROOT}/liblammps.so.0" "${LAMMPS_ROOT}/lammps/liblammps.so.0"
                            "${LAMMPS_ROOT}/lib/python3*/site-packages/lammps/liblammps.so.0")
endif()
if(_lucy_pip_roots)
  list(GET _lucy_pip_roots 0 _lucy_pip_root)
  get_filename_component(_lucy_pip_root "${_lucy_pip_root}" DIRECTORY)
  message(STATUS "LAMMPS: Python package in ${_lucy_pip_root}")
  # the environment's MPICH, which liblammps.so.0 of the package links
  get_filename_component(_lucy_venv "${_lucy_pip_root}/../../../.." ABSOLUTE)
  if(NOT MPI_CXX_COMPILER AND EXISTS "${_lucy_venv}/bin/mpicxx")
    set(MPI_CXX_COMPILER "${_lucy_venv}/bin/mpicxx" CACHE FILEPATH "MPI C++ compiler wrapper")
  endif()
  find_package(MPI REQUIRED CXX)
  include("${_lucy_pip_root}/cmake/LAMMPS/LAMMPSConfigVersion.cmake")  # sets PACKAGE_VERSION
  set(LAMMPS_VERSION "${PACKAGE_VERSION}")
  add_library(LAMMPS::lammps SHARED IMPORTED)
  set_target_properties(LAMMPS::lammps PROPERTIES
    IMPORTED_LOCATION "${_lucy_pip_root}/liblammps.so.0"
    INTERFACE_INCLUDE_DIRECTORIES "${_lucy_pip_root}/include/lammps"
    INTERFACE_COMPILE_DEFINITIONS LAMMPS_SMALLBIG
    INTERFACE_LINK_LIBRARIES MPI::MPI_CXX)
else()
  find_package(LAMMPS REQUIRED)  # searches LAMMPS_ROOT first (CMP0074); sets LAMMPS_VERSION
endif()

# `plugin load` compares the plugin's version string with the running LAMMPS's ("29 Sep 2021");
# the configs give it as 20210929 (Debian, source builds) or 2025.7.22.4 (PyPI)
if(LAMMPS_VERSION MATCHES "^([0-9][0-9][0-9][0-9])([0-9][0-9])([0-9][0-9])$")
elseif(LAMMPS_VERSION MATCHES "^([0-9][0-9][0-9][0-9])\\.([0-9]+)\\.([0-9]+)")
else()
  message(FATAL_ERROR "LAMMPS version '${LAMMPS_VERSION}' of the LAMMPS config: expected "
                      "YYYYMMDD or YYYY.M.D[.update]")
endif()
set(_lucy_year "${CMAKE_MATCH_1}")
math(EXPR _lucy_month "${CMAKE_MATCH_2}")
math(EXPR _lucy_day "${CMAKE_MATCH_3}")
set(_lucy_months Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec)
math(EXPR _lucy_index "${_lucy_month} - 1")
list(GET _lucy_months ${_lucy_index} _lucy_month_name)
math(EXPR LUCY_LAMMPS_VERSION_ID "${_lucy_year} * 10000 + ${_lucy_month} * 100 + ${_lucy_day}")
set(LUCY_LAMMPS_VERSION "${_lucy_day} ${_lucy_month_name} ${_lucy_year}")
message(STATUS "LAMMPS: building the LUCY plugin for LAMMPS ${LUCY_LAMMPS_VERSION}")

get_target_property(_lucy_lammps_includes LAMMPS::lammps INTERFACE_INCLUDE_DIRECTORIES)
find_file(_lucy_bundled_fmt fmt/format.h PATHS ${_lucy_lammps_includes} NO_DEFAULT_PATH)

add_library(lucyplugin MODULE
  src/lucyplugin.cpp
  src/pair_lucy.cpp
  src/lucy_neigh_list.cpp
  src/lucy_cluster_list.cpp
  src/lucy_kernel_cluster.cpp
  src/lucy_kernel.cpp
  src/lucy_kernel_generic.cpp
  src/lucy_kernel_avx512.cpp
  src/lucy_simd.cpp
  src/fix_reflect_internal.cpp
  src/compute_fourier_modes.cpp)
if(NOT _lucy_bundled_fmt)
  # fmt_compat stands in for the fmt headers liblammps-dev lacks (a LAMMPS that installs its
  # bundled fmt, as PyPI's does, needs none)
  target_include_directories(lucyplugin BEFORE PRIVATE src/fmt_compat)
endif()
target_include_directories(lucyplugin PRIVATE src)
target_compile_definitions(lucyplugin PRIVATE "LAMMPS_VERSION=\"${LUCY_LAMMPS_VERSION}\"")
# no errno from sqrt() (the bare sqrt instruction) and "omp simd" vectorization of the pair loop
target_compile_options(lucyplugin PRIVATE -Wall -Wextra -fno-math-errno -fopenmp-simd)
target_link_libraries(lucyplugin PRIVATE LAMMPS::lammps)
# the cluster kernel's ev form gives the plain form's forces to the bit only if GCC fuses
# no multiply-add of its own (where it fuses depends on the code around, which the forms differ
# in): its FMAs are the ones the source writes
set_source_files_properties(src/lucy_kernel_cluster.cpp PROPERTIES
  COMPILE_OPTIONS -ffp-contract=off)

# lucyversion.so: only LAMMPS's C library interface (the same in every version), so it loads
# into any LAMMPS and tells the loaders which LAMMPS the plugin was built for and which runs
add_library(lucyversion MODULE src/lucyversion.cpp)
target_compile_definitions(lucyversion PRIVATE "LUCY_LAMMPS_VERSION_ID=${LUCY_LAMMPS_VERSION_ID}")
target_compile_options(lucyversion PRIVATE -Wall -Wextra)
target_link_libraries(lucyversion PRIVATE LAMMPS::lammps)
# no MPI library of its own: it runs inside whichever LAMMPS loads it
target_link_options(lucyversion PRIVATE -Wl,--as-needed)

foreach(target lucyplugin lucyversion)
  # an unresolved symbol (e.g. an fmt 9 instantiation liblammps does not export) fails the link
  target_link_options(${target} PRIVATE -Wl,-z,defs)

  set_target_properties(${target} PROPERTIES
    PREFIX ""
    SUFFIX ".so"
    LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
endforeach()

# include file that checks the LAMMPS version and loads the styles: `plugin load` where LAMMPS
# has the PLUGIN package, else through the PYTHON package
set(LUCY_PLUGIN_PATH "${CMAKE_BINARY_DIR}/lucyplugin.so")
set(LUCY_VERSION_PATH "${CMAKE_BINARY_DIR}/lucyversion.so")
configure_file(src/lucyplugin.lmp.in "${CMAKE_BINARY_DIR}/lucyplugin.lmp" @ONLY)
