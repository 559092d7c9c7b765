# The Waco arm bridge over UDP (docs/hil_wire.md, "Arm"): the pure frame codec
# (arm_bridge_protocol, with its CRC-32) and the driver.
waco_module(waco_drivers_arm_bridge
  SOURCES src/arm_bridge_protocol.cpp src/arm_bridge_driver.cpp
  DEPS waco_drivers_common waco_common waco_hal_iface Threads::Threads)
