# The base's Roboteq-style motor controller (docs/hil_wire.md, "Base"): the pure
# ASCII codec (roboteq_protocol) and the driver's I/O thread around it.
waco_module(waco_drivers_roboteq
  SOURCES src/roboteq_protocol.cpp src/roboteq_driver.cpp
  DEPS waco_drivers_common waco_common waco_hal_iface Threads::Threads)
