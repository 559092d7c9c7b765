# Whole-body motion controller (paper Sec. III-E): differential-drive feed-forward
# with slip integral for the base, inverse-dynamics torque control for the arm.
waco_module(waco_control
  SOURCES src/arm_dynamics.cpp src/arm_controller.cpp src/base_controller.cpp src/whole_body_controller.cpp
          src/joint_tracking_watch.cpp
  DEPS waco_common waco_hal_iface Eigen3::Eigen)
