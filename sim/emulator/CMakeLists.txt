# The device emulator: each device a pure state machine (bytes in, bytes out,
# fed from the simulated robot), and the process loop that paces the simulation
# to the wall clock and serves the devices on their endpoints. Shares no code
# with drivers/ (cmake/WacoLayering.cmake checks it).
set(_sources line_buffer.cpp vlp16_emitter.cpp mti_device.cpp roboteq_device.cpp laser_head_device.cpp
    arm_bridge_device.cpp truth_stream.cpp emulator.cpp)
set(_present "")
foreach(f IN LISTS _sources)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${f})
    list(APPEND _present src/${f})
  endif()
endforeach()
waco_module(waco_emulator
  SOURCES ${_present}
  DEPS waco_sim waco_common waco_hal_iface
  PRIVATE_DEPS spdlog::spdlog nlohmann_json::nlohmann_json)
