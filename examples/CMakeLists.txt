# Example structure solvers built against the INSTALLED coupling package, as a project outside
# this tree would build them (docs/package.md):
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-examples
# tests/package/ does exactly this against a fresh install in a temporary prefix.
cmake_minimum_required(VERSION 3.16)
project(fsi_coupling_examples LANGUAGES C CXX)

find_package(fsi_coupling 0.1 CONFIG REQUIRED)
message(STATUS "fsi_coupling ${fsi_coupling_VERSION}, protocol version "
               "${fsi_coupling_PROTOCOL_VERSION}")

# The C++ API: fsi/coupling/structure_endpoint.hpp (C++17, which the imported target requires).
add_executable(spring_damper_cpp spring_damper.cc)
target_link_libraries(spring_damper_cpp PRIVATE fsi_coupling::fsi_coupling)

# The C API: fsi_coupling.h, compiled as C (C99, no C++ in sight).
add_executable(spring_damper_c spring_damper.c)
set_target_properties(spring_damper_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(spring_damper_c PRIVATE fsi_coupling::fsi_coupling m)

# Fortran through iso_c_binding, against the same C API, where a Fortran compiler is installed
# (gfortran; optional: the project itself needs none).
include(CheckLanguage)
check_language(Fortran)
if(CMAKE_Fortran_COMPILER)
  enable_language(Fortran)
  add_executable(spring_damper_f90 spring_damper.f90)
  target_compile_options(spring_damper_f90 PRIVATE -std=f2018 -Wall -Wextra)
  target_link_libraries(spring_damper_f90 PRIVATE fsi_coupling::fsi_coupling)
endif()

# The build tree's RPATH names the prefix's lib/ (CMake adds the folder of every linked shared
# library), so the examples run without LD_LIBRARY_PATH.
foreach(t spring_damper_cpp spring_damper_c)
  target_compile_options(${t} PRIVATE -Wall -Wextra)
endforeach()
