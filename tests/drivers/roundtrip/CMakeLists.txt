# The cross-check of the two independent sides of docs/hil_wire.md: what the
# device emulator (sim/emulator) encodes, the drivers (drivers/) decode, and the
# other way round. Pure codecs and state machines: no sockets, threads or timing.
waco_test(test_drivers_roundtrip
  SOURCES drivers/roundtrip/vlp16_roundtrip_test.cpp drivers/roundtrip/xsens_roundtrip_test.cpp
          drivers/roundtrip/roboteq_roundtrip_test.cpp drivers/roundtrip/laser_head_roundtrip_test.cpp
          drivers/roundtrip/arm_bridge_roundtrip_test.cpp
  DEPS waco_emulator waco_drivers_vlp16 waco_drivers_xsens waco_drivers_roboteq waco_drivers_laser_head
       waco_drivers_arm_bridge waco_test_support)
