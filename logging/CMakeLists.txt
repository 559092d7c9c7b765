# Logs that robotics tools open (docs/logs.md): the MCAP file format, the
# Foxglove and waco message schemas with their codecs, the Foxglove WebSocket
# live view, and the replay of a recorded run through hal_iface.
foreach(m mcap foxglove live replay)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()
