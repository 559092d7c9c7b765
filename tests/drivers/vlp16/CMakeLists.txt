# The VLP-16 driver: the codec against hand-built bytes, the revolution
# assembler, and the driver over UDP on loopback.
waco_test(test_drivers_vlp16
  SOURCES drivers/vlp16/vlp16_protocol_test.cpp drivers/vlp16/scan_assembler_test.cpp
          drivers/vlp16/vlp16_driver_test.cpp
  DEPS waco_drivers_vlp16 waco_test_support)
