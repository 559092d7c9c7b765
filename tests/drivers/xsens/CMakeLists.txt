# The Xsens MTi-100 driver: the Xbus codec against hand-built bytes, and the
# driver against a device the test plays on a pseudo-terminal.
waco_test(test_drivers_xsens
  SOURCES drivers/xsens/xbus_protocol_test.cpp drivers/xsens/mti_driver_test.cpp
  DEPS waco_drivers_xsens waco_test_support)
