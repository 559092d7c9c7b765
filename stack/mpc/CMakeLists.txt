# Whole-body MPC (paper Sec. III-D.2): kinematic model, named cost terms, iLQR.
waco_module(waco_mpc
  SOURCES src/params.cpp src/model.cpp src/reference.cpp src/cost_terms.cpp src/problem.cpp src/ilqr.cpp src/mpc.cpp src/approach.cpp
  DEPS waco_common Ceres::ceres Eigen3::Eigen)

# The optimality reference: a full nonlinear solve by IPOPT when the build finds
# it (coinor-libipopt-dev, optional); without it SolveWithIpopt reports
# available = false.
pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
if(IPOPT_FOUND)
  waco_module(waco_mpc_ipopt SOURCES src/ipopt_reference.cpp DEPS waco_mpc PRIVATE_DEPS PkgConfig::IPOPT)
  target_compile_definitions(waco_mpc_ipopt PRIVATE WACO_HAVE_IPOPT)
  message(STATUS "waco_mpc: IPOPT ${IPOPT_VERSION} found, optimality reference enabled")
else()
  waco_module(waco_mpc_ipopt SOURCES src/ipopt_reference.cpp DEPS waco_mpc)
  message(STATUS "waco_mpc: IPOPT not found, optimality reference disabled")
endif()

