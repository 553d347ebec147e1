# ldrn_rinex: RINEX observation files (see obs.hpp)
ldrn_library(ldrn_rinex
  SOURCES obs_reader.cpp obs_writer.cpp obs_codes.cpp line_source.cpp antenna_delta.cpp
  DEPS ldrn_gnss)

ldrn_test(rinex_test
  SOURCES tests/obs_read_test.cpp tests/obs_write_test.cpp tests/obs_malformed_test.cpp
          tests/obs_mutation_test.cpp tests/fields_test.cpp tests/antenna_delta_test.cpp
  DEPS ldrn_rinex
  LABELS unit)

add_executable(bench_rinex_obs bench/obs_read_bench.cpp)
target_compile_options(bench_rinex_obs PRIVATE ${LDRN_WARNINGS})
target_compile_definitions(bench_rinex_obs PRIVATE LDRN_SHARED_DATA_DIR="${LDRN_SHARED_DATA}")
target_link_libraries(bench_rinex_obs PRIVATE ldrn_rinex benchmark::benchmark)

option(LDRN_FUZZ "Build libFuzzer targets (clang only)" OFF)
if(LDRN_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(fuzz_rinex_obs fuzz/obs_fuzz.cpp)
  target_compile_options(fuzz_rinex_obs PRIVATE ${LDRN_WARNINGS} -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_rinex_obs PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_rinex_obs PRIVATE ldrn_rinex)
endif()
