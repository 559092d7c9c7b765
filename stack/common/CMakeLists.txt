waco_module(waco_common
  SOURCES src/config.cpp src/geometry.cpp src/robot_model.cpp src/building_model.cpp
          src/ray_caster.cpp src/random.cpp src/background_worker.cpp src/io.cpp src/drives.cpp src/base_geometry.cpp
  DEPS Eigen3::Eigen yaml-cpp
  PRIVATE_DEPS urdfdom::urdfdom_model assimp::assimp embree)
