ldrn_library(ldrn_ifgen SOURCES open_sky_source.cpp ifgen.cpp ifgen_hwy.cpp
             DEPS ldrn_sim_navsym ldrn_sdr ldrn_navcodec ldrn_nav fmt::fmt nlohmann_json::nlohmann_json)  # Highway through ldrn_sdr
# The Highway kernels must round each product before the sum, as the scalar loops they replace do
# (no fused multiply-add on the targets that have one): same samples bit for bit.
set_source_files_properties(ifgen_hwy.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
add_executable(ldrn_ifgen_app ifgen_main.cpp)
set_target_properties(ldrn_ifgen_app PROPERTIES OUTPUT_NAME ldrn_ifgen)
target_compile_options(ldrn_ifgen_app PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_ifgen_app PRIVATE ldrn_ifgen CLI11::CLI11)
ldrn_test(ifgen_test SOURCES tests/ifgen_test.cpp DEPS ldrn_ifgen LABELS unit)
ldrn_test(ifgen_kernel_test SOURCES tests/ifgen_kernel_test.cpp DEPS ldrn_ifgen LABELS property)
# The receiver's replica (common/sdr/replica) against what this generator transmits.
ldrn_test(replica_ifgen_test SOURCES tests/replica_ifgen_test.cpp DEPS ldrn_ifgen LABELS unit)
# The receiver's sample sources (common/sdr/io) read what the IF generator writes: SigMF files
# (sigmf_meta_json) and `ldrn_ifgen --out -` through a pipe. Here, not in common/: it needs sim/.
ldrn_test(sdr_io_ifgen_test SOURCES tests/sdr_io_roundtrip_test.cpp DEPS ldrn_sdr_io ldrn_ifgen LABELS unit)
add_dependencies(sdr_io_ifgen_test ldrn_ifgen_app)
target_compile_definitions(sdr_io_ifgen_test PRIVATE LDRN_IFGEN_BIN="$<TARGET_FILE:ldrn_ifgen_app>")
# GNSS-SDR acceptance (deploy/gnss-sdr/run_acceptance.sh): ~35 s, ~1 GB of temporary IF; skips
# (exit 77) without gnss-sdr or the shared nav file.
add_test(NAME gnss_sdr_acceptance
         COMMAND ${PROJECT_SOURCE_DIR}/deploy/gnss-sdr/run_acceptance.sh $<TARGET_FILE:ldrn_ifgen_app>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(gnss_sdr_acceptance PROPERTIES LABELS slow SKIP_RETURN_CODE 77 TIMEOUT 600
                     ENVIRONMENT "LDRN_SHARED_DATA=${LDRN_SHARED_DATA}")
add_executable(bench_ifgen bench_ifgen.cpp)
target_compile_options(bench_ifgen PRIVATE ${LDRN_WARNINGS})
target_link_libraries(bench_ifgen PRIVATE ldrn_ifgen benchmark::benchmark)
add_executable(ldrn_acq_compare acq_compare_main.cpp)
target_compile_options(ldrn_acq_compare PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_acq_compare PRIVATE ldrn_ifgen CLI11::CLI11)
add_test(NAME ifgen_stream_stdout COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/stream_test.sh $<TARGET_FILE:ldrn_ifgen_app>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(ifgen_stream_stdout PROPERTIES LABELS unit SKIP_RETURN_CODE 77
                     ENVIRONMENT "LDRN_SHARED_DATA=${LDRN_SHARED_DATA}")
# Galileo E1 through gnss-sdr (deploy/gnss-sdr/run_signal_try.sh e1): ~50 s.
add_test(NAME gnss_sdr_galileo_e1
         COMMAND ${PROJECT_SOURCE_DIR}/deploy/gnss-sdr/run_signal_try.sh $<TARGET_FILE:ldrn_ifgen_app> e1
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(gnss_sdr_galileo_e1 PROPERTIES LABELS slow SKIP_RETURN_CODE 77 TIMEOUT 600
                     ENVIRONMENT "LDRN_SHARED_DATA=${LDRN_SHARED_DATA}")
