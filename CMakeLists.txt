cmake_minimum_required(VERSION 3.20)
project(mps_fem_fsi LANGUAGES C CXX VERSION 0.1.0)

# Release unless told otherwise: every figure we publish comes from optimised code.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
# The ABI of the installed C API (coupling_lib/include/fsi_coupling.h): libfsi_coupling.so's
# SOVERSION and the header's FSI_COUPLING_ABI_VERSION. Bump it when a declaration there changes
# incompatibly.
set(FSI_COUPLING_ABI_VERSION 1)

# Parts to build, for working on one component at a time: "fluid_mps;structure_fem;..." (empty = all).
# tests/<part> and bench/<part> follow their part; runtime, interface and coupling_lib always build.
set(FSI_PARTS "" CACHE STRING "Semicolon list of parts to build (empty: all)")
function(fsi_part_enabled part out)
  if(NOT FSI_PARTS OR part IN_LIST FSI_PARTS OR part STREQUAL "runtime" OR part STREQUAL "coupling")
    set(${out} TRUE PARENT_SCOPE)
  else()
    set(${out} FALSE PARENT_SCOPE)
  endif()
endfunction()
# Adds every <dir>/<part>/CMakeLists.txt whose part is enabled.
function(fsi_add_part_dirs dir)
  file(GLOB _subdirs LIST_DIRECTORIES true ${dir}/*)
  foreach(_d ${_subdirs})
    get_filename_component(_name ${_d} NAME)
    fsi_part_enabled(${_name} _on)
    if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt AND _on)
      add_subdirectory(${_d})
    endif()
  endforeach()
endfunction()
option(FSI_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FSI_BUILD_BENCH "Build the Google Benchmark programs" ON)
# Portable by default: a binary built here must run (and run under valgrind) on any x86-64.
# FSI_NATIVE=ON compiles the fluid solver core and its benchmark for this machine's CPU
# (-march=native: AVX2/AVX-512 where present); such binaries may die with SIGILL elsewhere.
# Measured effect: bench/README.md.
option(FSI_NATIVE "Compile the fluid solver core and its benchmark with -march=native" OFF)
function(fsi_native target)
  if(FSI_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()

# Warnings for our own targets only (third-party headers are included as SYSTEM).
function(fsi_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
endfunction()

# ---- dependencies, all from Debian packages (scripts/setup installs them) ----
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
find_path(CPPZMQ_INCLUDE_DIR zmq.hpp REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
# Serial HDF5 for fluid_mps and structure_rigid. structure_fem gets HDF5 through deal.II
# (Debian builds deal.II against the OpenMPI HDF5): never link both into one executable.
pkg_check_modules(HDF5S REQUIRED IMPORTED_TARGET hdf5-serial)

enable_testing()
if(FSI_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(interface)
add_subdirectory(coupling_lib)
# Solver executables: fluid_mps, structure_fem (deal.II), structure_rigid, ...
foreach(_part fluid_mps structure_fem structure_rigid)
  fsi_part_enabled(${_part} _on)
  if(_on AND EXISTS ${PROJECT_SOURCE_DIR}/${_part}/CMakeLists.txt)
    add_subdirectory(${_part})
  endif()
endforeach()
# `cmake --install build --prefix P` also installs the solvers, so that `P/bin/fsi run` finds
# fluid_mps beside itself (docs/package.md); the coupling package itself: coupling_lib/install.cmake.
foreach(_exe fluid_mps structure_rigid structure_fem)
  if(TARGET ${_exe})
    install(TARGETS ${_exe} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
if(FSI_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(FSI_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
