# What every driver shares: the robot clock, the device-clock mapping, link
# counters, health texts, the I/O thread, and for the ASCII serial protocols the
# line splitter and the serial line link.
waco_module(waco_drivers_common
  SOURCES src/clock.cpp src/health_text.cpp src/io_thread.cpp src/line_splitter.cpp src/line_link.cpp
  DEPS waco_common waco_hal_iface Threads::Threads)
