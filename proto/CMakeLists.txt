# proto: LDRN network messages. The IDL is compiled by idlc into C (ldrn_v1.c/.h, ldrn_v2.c/.h in
# the build tree; ldrn_v2.idl includes ldrn_v1.idl); the generated INTERFACE target would recompile ldrn_v1.c into every target linking it,
# so it is wrapped once in the static library ldrn_proto_idl.
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET ldrn_proto_idl_gen FILES idl/ldrn_v1.idl idl/ldrn_v2.idl DEFAULT_EXTENSIBILITY final)
add_library(ldrn_proto_idl STATIC)
target_link_libraries(ldrn_proto_idl PRIVATE ldrn_proto_idl_gen PUBLIC CycloneDDS::ddsc)
target_include_directories(ldrn_proto_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

ldrn_library(ldrn_proto SOURCES convert.cpp qos.cpp dds.cpp
             DEPS ldrn_proto_idl ldrn_gnss ldrn_nav fmt::fmt)

# ldrn_dds_test(name SOURCES .. DEPS ..): like ldrn_test with label dds; the binary sets
# CYCLONEDDS_URI to deploy/dds/loopback.xml at start-up (tests/dds_test_env.cpp, inherited by the
# programs the tests start) and LDRN_BIN_DIR to the build's bin directory.
function(ldrn_dds_test name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  ldrn_test_executable(${name} ${A_SOURCES} ${PROJECT_SOURCE_DIR}/proto/tests/dds_test_env.cpp)
  target_compile_options(${name} PRIVATE ${LDRN_WARNINGS})
  target_compile_definitions(${name} PRIVATE LDRN_DDS_URI="file://${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml" LDRN_BIN_DIR_PATH="${CMAKE_BINARY_DIR}/bin")
  target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT BUILD_TESTING)
    return()
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS dds
               ENVIRONMENT "LDRN_SHARED_DATA=${LDRN_SHARED_DATA}"
    DISCOVERY_TIMEOUT 30)
endfunction()

ldrn_test(proto_test SOURCES tests/convert_test.cpp tests/partition_test.cpp tests/dds_fuzz_test.cpp fuzz/dds_fuzz_body.cpp
          DEPS ldrn_proto LABELS unit)
# libFuzzer target of the DDS-sample validation path and its seed writer (top-level LDRN_FUZZ;
# run with deploy/fuzz/run.sh dds).
if(LDRN_FUZZ)
  add_executable(fuzz_dds fuzz/dds_fuzz.cpp fuzz/dds_fuzz_body.cpp)
  target_compile_options(fuzz_dds PRIVATE ${LDRN_WARNINGS})
  target_link_options(fuzz_dds PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_dds PRIVATE ldrn_proto)
  add_executable(dds_fuzz_seeds fuzz/dds_fuzz_seeds.cpp fuzz/dds_fuzz_body.cpp)
  target_link_libraries(dds_fuzz_seeds PRIVATE ldrn_proto ldrn_nav)
endif()
ldrn_test(proto_property_test SOURCES tests/bitstream_property_test.cpp DEPS ldrn_proto LABELS property)
ldrn_dds_test(proto_dds_test SOURCES tests/loopback_test.cpp DEPS ldrn_proto)
