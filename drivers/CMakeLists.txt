# Device drivers behind hal_iface (docs/hil_wire.md): one folder per device, each
# a pure decoder/encoder of its wire format plus a thin I/O thread; hardware_robot
# owns them all. Depends on common/ and hal_iface/ only: the same drivers talk to
# the device emulator (hil) and to the robot (hardware).
add_subdirectory(common)
foreach(device vlp16 xsens roboteq laser_head arm_bridge hardware_robot)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${device}/CMakeLists.txt)
    add_subdirectory(${device})
  endif()
endforeach()
