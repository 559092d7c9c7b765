waco_module(waco_manager
  SOURCES src/station_executor.cpp
  DEPS waco_fine_localization waco_arm_motion waco_common waco_hal_iface)
