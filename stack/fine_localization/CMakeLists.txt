waco_module(waco_fine_localization
  SOURCES src/hal.cpp src/hal_poses.cpp src/calibration.cpp
  DEPS waco_common waco_arm_motion Ceres::ceres)
