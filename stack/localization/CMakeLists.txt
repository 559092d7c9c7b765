waco_module(waco_localization
  SOURCES src/model_map.cpp src/icp.cpp src/deskew.cpp
  DEPS waco_common waco_hal_iface
  PRIVATE_DEPS nanoflann::nanoflann)
