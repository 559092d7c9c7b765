waco_module(waco_hal_iface
  SOURCES src/robot_interface.cpp src/mock_robot.cpp src/multiplexer.cpp)
