waco_module(waco_arm_motion
  SOURCES src/ik.cpp src/pose_interpolation.cpp
  DEPS waco_common)
