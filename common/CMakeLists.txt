# What the simulator and the stack share without sharing state: robot model,
# building model, ray casting, configuration loading, random streams, file
# output, statistics, the data lookup, the always-on profile. Depends on nothing
# of ours.
waco_module(waco_common
  SOURCES src/config.cpp src/geometry.cpp src/robot_model.cpp src/stats.cpp src/building_model.cpp
          src/ray_caster.cpp src/random.cpp src/io.cpp src/base_geometry.cpp src/data_path.cpp src/posix_io.cpp
          src/ifc_file.cpp src/json_depth.cpp src/base64.cpp src/profile.cpp
          src/thread_priority.cpp
  DEPS Eigen3::Eigen yaml-cpp
  PRIVATE_DEPS urdfdom::urdfdom_model assimp::assimp embree)
# The source tree is the last place the data lookup tries (common/data_path.hpp).
set_source_files_properties(src/data_path.cpp PROPERTIES COMPILE_DEFINITIONS WACO_SOURCE_DIR="${WACO_SOURCE_DIR}")
