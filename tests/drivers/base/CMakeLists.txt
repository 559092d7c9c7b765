# The base motor controller, the laser head and the arm bridge drivers: each
# codec against bytes and lines written out from docs/hil_wire.md, and each
# driver against a fake device played by the test (a pseudo-terminal, a UDP socket).
waco_test(test_drivers_base
  SOURCES drivers/base/roboteq_test.cpp drivers/base/laser_head_test.cpp drivers/base/arm_bridge_test.cpp
  DEPS waco_drivers_roboteq waco_drivers_laser_head waco_drivers_arm_bridge waco_test_support)
