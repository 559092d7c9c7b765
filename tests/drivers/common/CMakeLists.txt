waco_test(test_drivers_common
  SOURCES drivers/common/clock_test.cpp drivers/common/io_thread_test.cpp
  DEPS waco_drivers_common waco_common)
