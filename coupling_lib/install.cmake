# `cmake --install build --prefix P`: the coupling library as a package for solvers outside this
# tree (docs/package.md). What lands in P:
#   include/fsi_coupling.h                  the C API
#   include/fsi_interface/*.hpp             the wire contract (header-only C++)
#   include/fsi/{case_file,cli,error,output}.hpp, include/fsi/coupling/*.hpp   the C++ API
#   lib/libfsi_coupling.so.MAJOR            runtime + coupling + C API (ZeroMQ and toml++ inside)
#   lib/cmake/fsi_coupling/                 find_package(fsi_coupling CONFIG): fsi_coupling::fsi_coupling
#   lib/pkgconfig/fsi_coupling.pc           pkg-config --cflags --libs fsi_coupling
#   lib/python3/site-packages/fsi_coupling/ import fsi_coupling (ctypes over the C API)
#   bin/fsi, fsi_fluid_peer, fsi_conformance (and the solvers, top-level CMakeLists.txt)
# No installed header includes a third-party header: cppzmq and toml++ stay inside the library.
include(CMakePackageConfigHelpers)

set(FSI_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/fsi_coupling)
set(FSI_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/site-packages CACHE STRING
  "Where `cmake --install` puts the Python module fsi_coupling (relative to the prefix)")

install(TARGETS fsi_coupling_shared EXPORT fsi_couplingTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES include/fsi_coupling.h ${CMAKE_CURRENT_BINARY_DIR}/include/fsi_coupling_version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES include/fsi/case_file.hpp include/fsi/cli.hpp include/fsi/error.hpp
  include/fsi/output.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fsi)
install(DIRECTORY include/fsi/coupling DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fsi
  FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/interface/include/fsi_interface
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_SOURCE_DIR}/interface/PROTOCOL.md
  DESTINATION ${CMAKE_INSTALL_DATADIR}/fsi_coupling)
install(TARGETS fsi fsi_fluid_peer fsi_conformance RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# CMake package. Only Threads is a dependency users see: ZeroMQ and toml++ are private to the
# shared library (its DT_NEEDED entries find them at run time).
install(EXPORT fsi_couplingTargets NAMESPACE fsi_coupling:: DESTINATION ${FSI_CMAKE_INSTALL_DIR})
configure_package_config_file(cmake/fsi_couplingConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/fsi_couplingConfig.cmake INSTALL_DESTINATION ${FSI_CMAKE_INSTALL_DIR}
  PATH_VARS FSI_PYTHON_INSTALL_DIR CMAKE_INSTALL_BINDIR)
# 0.x: a minor release may break the API, so only the same MAJOR.MINOR satisfies a request.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/fsi_couplingConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fsi_couplingConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/fsi_couplingConfigVersion.cmake DESTINATION ${FSI_CMAKE_INSTALL_DIR})

# pkg-config, relocatable (paths relative to the .pc file, so a moved prefix still works).
file(RELATIVE_PATH FSI_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" FSI_PC_TO_PREFIX "${FSI_PC_TO_PREFIX}")
configure_file(cmake/fsi_coupling.pc.in ${CMAKE_CURRENT_BINARY_DIR}/fsi_coupling.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fsi_coupling.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# Python module: the package plus _library.py saying where the shared library is, relative to
# the package (installed) or absolute (the build tree's copy in build/python, for in-tree tests
# and bench/: PYTHONPATH=build/python).
set(FSI_SONAME libfsi_coupling.so.${FSI_COUPLING_ABI_VERSION})
file(RELATIVE_PATH FSI_PY_TO_LIB /${FSI_PYTHON_INSTALL_DIR}/fsi_coupling /${CMAKE_INSTALL_LIBDIR})
set(FSI_PY_LIBRARY "os.path.join(os.path.dirname(__file__), '${FSI_PY_TO_LIB}', '${FSI_SONAME}')")
configure_file(python/_library.py.in ${CMAKE_CURRENT_BINARY_DIR}/python_install/_library.py @ONLY)
set(FSI_PY_LIBRARY "'${CMAKE_LIBRARY_OUTPUT_DIRECTORY}/${FSI_SONAME}'")
configure_file(python/_library.py.in ${PROJECT_BINARY_DIR}/python/fsi_coupling/_library.py @ONLY)
configure_file(python/fsi_coupling/__init__.py ${PROJECT_BINARY_DIR}/python/fsi_coupling/__init__.py
  COPYONLY)
install(FILES python/fsi_coupling/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/python_install/_library.py
  DESTINATION ${FSI_PYTHON_INSTALL_DIR}/fsi_coupling)
