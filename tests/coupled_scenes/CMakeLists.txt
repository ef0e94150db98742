# The coupled smoke scenes of issue 5: fluid_mps and structure_rigid as real processes over
# ipc://, started by `fsi run` on the cases in cases/ at a coarsened resolution (20 mm). Three
# executables so that ctest -j runs the two scenes side by side (flap 105 s, floating block 90 s,
# failures 13 s in the full run; a coupled run keeps one core busy: the fluid and structure_rigid
# take turns).
if(TARGET fluid_mps_core)
  fsi_add_gtest(test_draft_probe SOURCES test_draft_probe.cc LIBS fluid_mps_core LABELS unit)
endif()
if(TARGET fluid_mps AND TARGET structure_rigid AND TARGET fsi)
  foreach(t floating_block flap coupled_failures)
    fsi_add_gtest(test_${t}
      SOURCES test_${t}.cc
      LIBS fsi_runtime
      LABELS integration TIMEOUT 300)
    add_dependencies(test_${t} fluid_mps structure_rigid fsi)
  endforeach()
endif()
# Issue 7: the dam break with an elastic obstacle (fluid_mps + structure_fem), the quasi-2D
# slice at the seed's spacings to t = 0.3 s (599 s in the full run; its waits are 1,700 s).
if(TARGET fluid_mps AND TARGET structure_fem AND TARGET fsi)
  fsi_add_gtest(test_dam_break_elastic
    SOURCES test_dam_break_elastic.cc
    LIBS fsi_runtime fluid_mps_core
    LABELS slow TIMEOUT 1800)
  add_dependencies(test_dam_break_elastic fluid_mps structure_fem fsi)
endif()
# Issue 6: water entry of a rigid cylinder (fluid_mps + structure_rigid), the multi-resolution
# model at coarsen 2 (20/40/60 mm particles) to t sqrt(g/D) = 1.93, and the plane models (671 s
# in the full run; its longest wait is 880 s, four runs one after another).
if(TARGET fluid_mps AND TARGET structure_rigid AND TARGET fsi)
  fsi_add_gtest(test_water_entry
    SOURCES test_water_entry.cc
    LIBS fsi_runtime
    LABELS slow TIMEOUT 1500)
  add_dependencies(test_water_entry fluid_mps structure_rigid fsi)
endif()
# Issue 17: coupled plane (dimension = 2) scenes, the floating block's section with
# structure_rigid, the 2D elastic-plate dam break with structure_fem and the adaptive plate
# (68 s together in the full run; its three waits, 120 + 170 + 280 s, fit in the TIMEOUT).
if(TARGET fluid_mps AND TARGET structure_fem AND TARGET structure_rigid AND TARGET fsi)
  fsi_add_gtest(test_coupled_plane
    SOURCES test_coupled_plane.cc
    LIBS fsi_runtime
    LABELS integration TIMEOUT 600)
  add_dependencies(test_coupled_plane fluid_mps structure_fem structure_rigid fsi)
endif()
# Issue 19: scene.xdmf written by `fsi run` (particles, walls, structure at the same times), on
# two short runs: the elastic plate (structure_fem) and the floating block (structure_rigid).
if(TARGET fluid_mps AND TARGET structure_fem AND TARGET structure_rigid AND TARGET fsi)
  fsi_add_gtest(test_scene_index
    SOURCES test_scene_index.cc
    LIBS fsi_runtime PkgConfig::HDF5S
    LABELS integration TIMEOUT 300)
  add_dependencies(test_scene_index fluid_mps structure_fem structure_rigid fsi)
endif()
# Issue 19: scripts/render_scene.py under pvbatch renders a short run's scene into a PNG that is
# not blank, and ParaView's default reader gets one cell per particle. Labelled optional: it is
# skipped (exit 77) where ParaView is not installed (scripts/setup --with-paraview).
if(TARGET fluid_mps AND TARGET structure_rigid AND TARGET fsi)
  add_test(NAME test_render_scene
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_render_scene.py
            ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_render_scene PROPERTIES
    LABELS "paraview;optional;integration" SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
# Issue 18: coupled checkpoint and restart through `fsi run --restart` after SIGKILL, bit for bit
# against the uninterrupted run: the floating block (structure_rigid) and, where structure_fem is
# built, the elastic plate; checkpoints of different exchanges refused (about 30 s).
if(TARGET fluid_mps AND TARGET structure_rigid AND TARGET fsi)
  fsi_add_gtest(test_checkpoint_coupled
    SOURCES test_checkpoint_coupled.cc
    LIBS fsi_point_frames PkgConfig::HDF5S
    LABELS integration TIMEOUT 600)
  add_dependencies(test_checkpoint_coupled fluid_mps structure_rigid fsi)
  if(TARGET structure_fem)
    target_compile_definitions(test_checkpoint_coupled PRIVATE FSI_WITH_FEM=1)
    add_dependencies(test_checkpoint_coupled structure_fem)
  endif()
endif()
# Issue 21: coupled runs with the fluid on 2 and 3 MPI ranks (fsi run --ranks N), the 2D plate
# against one rank, a killed fluid rank (249 s in the full run, 97 s beside one other test at load
# 4: slow by the full run's time; the ranks keep two cores busy).
if(TARGET fluid_mps AND TARGET structure_fem AND TARGET fsi)
  fsi_add_gtest(test_coupled_ranks
    SOURCES test_coupled_ranks.cc
    LIBS fsi_runtime
    LABELS slow TIMEOUT 900)
  add_dependencies(test_coupled_ranks fluid_mps structure_fem fsi)
  set_tests_properties(test_coupled_ranks PROPERTIES PROCESSORS 2)
endif()
