# HardwareRobot: the five drivers behind hal::RobotInterface (hil and hardware).
waco_module(waco_hardware_robot
  SOURCES src/hardware_robot.cpp
  DEPS waco_drivers_vlp16 waco_drivers_xsens waco_drivers_roboteq waco_drivers_laser_head waco_drivers_arm_bridge
       waco_drivers_common waco_common waco_hal_iface nlohmann_json::nlohmann_json)
