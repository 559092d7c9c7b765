# The laser head: three Dimetix-style distance sensors on one serial line
# (docs/hil_wire.md, "Laser head"): the pure ASCII codec and the driver.
waco_module(waco_drivers_laser_head
  SOURCES src/laser_head_protocol.cpp src/laser_head_driver.cpp
  DEPS waco_drivers_common waco_common waco_hal_iface Threads::Threads)
