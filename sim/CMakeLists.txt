# The simulator: MuJoCo physics of Waco in the as-built world, sensor models and
# ground truth, behind hal_iface. Knows nothing of the stack.
waco_module(waco_sim
  SOURCES src/drives.cpp src/surface.cpp src/site.cpp src/as_built.cpp src/collision_pieces.cpp src/mjcf_builder.cpp src/physics.cpp
          src/sensors/imu_model.cpp src/sensors/encoder_models.cpp src/sensors/vlp16_model.cpp
          src/sensors/laser_distance_model.cpp src/sim_robot.cpp
  DEPS waco_common waco_hal_iface mujoco::mujoco
  PRIVATE_DEPS spdlog::spdlog)

# The device emulator (waco emulate): the simulated devices behind their real
# wire protocols (docs/hil_wire.md).
add_subdirectory(emulator)
