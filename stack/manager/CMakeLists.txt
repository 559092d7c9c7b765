waco_module(waco_manager
  SOURCES src/station_executor.cpp src/whole_body_motion.cpp src/manager.cpp
  DEPS waco_fine_localization waco_arm_motion waco_mpc waco_control waco_planning waco_estimation waco_task_interface waco_localization
       waco_common waco_hal_iface)
