# ldrn_receiver_truth: a receiver's RINEX of a simulated open-sky station against the simulator's
# truth (deploy/experiments/receiver_open_sky.sh, receiver_baseline.sh). The error model is a
# library (observable_errors) with unit tests.
ldrn_library(ldrn_receiver_truth_lib SOURCES observable_errors.cpp phase_recovery.cpp DEPS ldrn_gnss)
add_executable(ldrn_receiver_truth main.cpp scenario_calibration.cpp trace_scoring.cpp)
target_compile_options(ldrn_receiver_truth PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_receiver_truth PRIVATE ldrn_receiver_truth_lib ldrn_sim ldrn_ifgen ldrn_sdr_config ldrn_sdr_tracking ldrn_rinex
                      ldrn_nav CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
ldrn_test(observable_errors_test SOURCES tests/observable_errors_test.cpp DEPS ldrn_receiver_truth_lib LABELS unit)
ldrn_test(phase_recovery_test SOURCES tests/phase_recovery_test.cpp DEPS ldrn_receiver_truth_lib LABELS unit)
