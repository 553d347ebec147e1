ldrn_library(ldrn_sdr_tracking SOURCES discriminators.cpp loop_filter.cpp carrier_policy.cpp cn0_estimator.cpp lock_detector.cpp bit_sync.cpp thermal_noise.cpp tracking_params.cpp
             DEPS ldrn_gnss Eigen3::Eigen)
ldrn_test(sdr_tracking_discriminators_test SOURCES tests/discriminators_test.cpp DEPS ldrn_sdr_tracking LABELS unit)
ldrn_test(sdr_tracking_loop_filter_test SOURCES tests/loop_filter_test.cpp DEPS ldrn_sdr_tracking LABELS unit)
ldrn_test(sdr_tracking_cn0_estimator_test SOURCES tests/cn0_estimator_test.cpp DEPS ldrn_sdr_tracking LABELS unit)
ldrn_test(sdr_tracking_lock_detector_test SOURCES tests/lock_detector_test.cpp DEPS ldrn_sdr_tracking LABELS unit)
ldrn_test(sdr_tracking_bit_sync_test SOURCES tests/bit_sync_test.cpp DEPS ldrn_sdr_tracking LABELS unit)
ldrn_test(sdr_tracking_thermal_noise_test SOURCES tests/thermal_noise_test.cpp DEPS ldrn_sdr_tracking LABELS unit)
ldrn_test(sdr_tracking_params_test SOURCES tests/tracking_params_test.cpp DEPS ldrn_sdr_tracking LABELS unit)
ldrn_test(sdr_tracking_carrier_policy_test SOURCES tests/carrier_policy_test.cpp DEPS ldrn_sdr_tracking LABELS unit)

add_executable(bench_sdr_tracking bench/tracking_bench.cpp)
target_compile_options(bench_sdr_tracking PRIVATE ${LDRN_WARNINGS})
target_link_libraries(bench_sdr_tracking PRIVATE ldrn_sdr_tracking benchmark::benchmark)
