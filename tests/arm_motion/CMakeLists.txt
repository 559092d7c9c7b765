waco_test(test_arm_motion
  SOURCES arm_motion/ik_test.cpp
  DEPS waco_arm_motion waco_sim waco_test_support)
