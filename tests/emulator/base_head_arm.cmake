# The emulator's base motor controller, laser head and arm bridge (issue #21):
# pure device state machines against hand-built lines and frames from
# docs/hil_wire.md.
waco_test(test_emulator_base_head_arm
  SOURCES emulator/roboteq_device_test.cpp emulator/laser_head_device_test.cpp emulator/arm_bridge_device_test.cpp
  DEPS waco_emulator)
