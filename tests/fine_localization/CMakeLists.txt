waco_test(test_fine_localization
  SOURCES fine_localization/hal_test.cpp
  DEPS waco_fine_localization waco_sim waco_test_support)
