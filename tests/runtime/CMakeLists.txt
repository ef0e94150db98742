fsi_add_gtest(test_runtime
  SOURCES test_case_file.cc test_output.cc
  LIBS fsi_runtime
  LABELS unit)
fsi_add_gtest(test_point_frames
  SOURCES test_point_frames.cc
  LIBS fsi_point_frames PkgConfig::HDF5S
  LABELS unit)
# Checkpoint files and the writers a restarted run continues (issue 18).
fsi_add_gtest(test_checkpoint_file
  SOURCES test_checkpoint.cc
  LIBS fsi_point_frames PkgConfig::HDF5S
  LABELS unit)
