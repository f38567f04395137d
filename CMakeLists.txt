# lucy-kappa: the LUCY plugin (pair_style lucy, fix reflect/internal) for LAMMPS 29 Sep 2021,
# built against an installed LAMMPS (Debian: liblammps-dev) as in examples/plugins.
cmake_minimum_required(VERSION 3.16)
project(lucyplugin VERSION 1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(LAMMPS REQUIRED)
# `plugin load` refuses a plugin whose version string differs from the running LAMMPS
set(LUCY_LAMMPS_VERSION "29 Sep 2021" CACHE STRING "LAMMPS version string the plugin is built for")

add_library(lucyplugin MODULE
  src/lucyplugin.cpp
  src/pair_lucy.cpp
  src/fix_reflect_internal.cpp)
# fmt_compat comes first: it stands in for the fmt headers liblammps-dev lacks
target_include_directories(lucyplugin BEFORE PRIVATE src/fmt_compat src)
target_compile_definitions(lucyplugin PRIVATE "LAMMPS_VERSION=\"${LUCY_LAMMPS_VERSION}\"")
# no errno from sqrt() (the bare sqrt instruction) and "omp simd" vectorization of the pair loop
target_compile_options(lucyplugin PRIVATE -Wall -Wextra -fno-math-errno -fopenmp-simd)
target_link_libraries(lucyplugin PRIVATE LAMMPS::lammps)
# an unresolved symbol (e.g. an fmt 9 instantiation liblammps does not export) fails the link
target_link_options(lucyplugin PRIVATE -Wl,-z,defs)
set_target_properties(lucyplugin PROPERTIES
  PREFIX ""
  SUFFIX ".so"
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")

# include file that registers the styles into a stock lmp through the PYTHON package
set(LUCY_PLUGIN_PATH "${CMAKE_BINARY_DIR}/lucyplugin.so")
configure_file(src/lucyplugin.lmp.in "${CMAKE_BINARY_DIR}/lucyplugin.lmp" @ONLY)
