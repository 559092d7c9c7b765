# Xsens MTi-100 over the MT binary protocol (Xbus): the pure codec
# (xbus_protocol.hpp) and the driver with its I/O thread (mti_driver.hpp).
waco_module(waco_drivers_xsens
  SOURCES src/xbus_protocol.cpp src/mti_driver.cpp
  DEPS waco_drivers_common waco_common waco_hal_iface)
