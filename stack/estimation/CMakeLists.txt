waco_module(waco_estimation
  SOURCES src/imu_preintegration.cpp src/state.cpp src/factors.cpp src/mhe.cpp src/estimator_node.cpp src/sensor_checks.cpp
  DEPS waco_localization waco_concurrency waco_common waco_hal_iface Ceres::ceres)
