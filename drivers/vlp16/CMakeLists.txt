# The Velodyne VLP-16 driver (docs/hil_wire.md): the pure packet codec, the
# revolution assembler and the UDP driver around them.
waco_module(waco_drivers_vlp16
  SOURCES src/vlp16_protocol.cpp src/scan_assembler.cpp src/vlp16_driver.cpp
  DEPS waco_drivers_common waco_common waco_hal_iface Threads::Threads)
