include(embed_data.cmake)
pkg_check_modules(FFTW3F REQUIRED IMPORTED_TARGET fftw3f)
# Google Highway (Debian libhwy-dev 1.0.3) for the correlator kernel, runtime-dispatched.
find_package(hwy REQUIRED)
ldrn_library(ldrn_sdr SOURCES codes.cpp sha256.cpp acquisition.cpp acquisition_hwy.cpp stream_clock.cpp replica.cpp correlator.cpp
                              correlator_hwy.cpp ${CMAKE_CURRENT_BINARY_DIR}/code_tables_data.cpp
             DEPS ldrn_gnss PkgConfig::FFTW3F hwy::hwy)
ldrn_test(sdr_codes_test SOURCES tests/codes_test.cpp DEPS ldrn_sdr LABELS unit)
ldrn_test(sdr_acquisition_test SOURCES tests/acquisition_test.cpp DEPS ldrn_sdr LABELS unit)
ldrn_test(sdr_replica_test SOURCES tests/replica_test.cpp DEPS ldrn_sdr LABELS unit)
ldrn_test(sdr_correlator_test SOURCES tests/correlator_test.cpp DEPS ldrn_sdr LABELS property)
# Correlator speed per channel (a program, not a test): build/bin/bench_correlator; run with taskset -c 0.
add_executable(bench_correlator bench/correlator_bench.cpp)
target_compile_options(bench_correlator PRIVATE ${LDRN_WARNINGS})
target_link_libraries(bench_correlator PRIVATE ldrn_sdr benchmark::benchmark)
# Acquisition speed per search (a program, not a test): build/bin/bench_acquisition; taskset -c 0.
add_executable(bench_acquisition bench/acquisition_bench.cpp)
target_compile_options(bench_acquisition PRIVATE ${LDRN_WARNINGS})
target_link_libraries(bench_acquisition PRIVATE ldrn_sdr benchmark::benchmark)
ldrn_test(sdr_stream_clock_test SOURCES tests/stream_clock_test.cpp DEPS ldrn_sdr LABELS unit)
ldrn_test(sdr_sample_window_test SOURCES tests/sample_window_test.cpp DEPS ldrn_sdr LABELS property)
add_subdirectory(io)
add_subdirectory(tracking)
add_subdirectory(telemetry)
add_subdirectory(vector_tracking)
add_subdirectory(channel)
add_subdirectory(receiver)
add_subdirectory(config)
