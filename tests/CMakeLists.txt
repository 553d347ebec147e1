# Cross-module tests: end-to-end runs on real data (bundled excerpt + ../shared/data).
ldrn_test(e2e_rtk_test SOURCES e2e/rtk_real_data_test.cpp
          DEPS ldrn_rover_app ldrn_metrics ldrn_rinex ldrn_solution LABELS scenario)
add_subdirectory(netns)
