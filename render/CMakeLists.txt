# Off-screen rendering (OSMesa, no display) and reports. Reads simulator state and
# logs; never runs the stack. Links OSMesa and not libGL: with glvnd linked, GL
# calls would go nowhere.
waco_module(waco_render
  SOURCES src/offscreen.cpp
  DEPS mujoco::mujoco Eigen3::Eigen
  PRIVATE_DEPS waco_common PkgConfig::OSMESA PNG::PNG)
