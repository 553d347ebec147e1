# Cross-process DDS tests (label dds; each test leases a DDS domain of its own, machine-wide
# exclusive, from 50..99: proto/tests/domain_lease.hpp; every process runs with
# CYCLONEDDS_URI = deploy/dds/loopback.xml). Added from rover/live/CMakeLists.txt so that every
# network program exists. The tests start build/bin programs: they depend on them.
ldrn_dds_test(dds_network_test SOURCES network_test.cpp bad_samples_test.cpp impersonation_test.cpp domain_lease_test.cpp symbols_test.cpp sbas_receiver_vote_test.cpp
                                      receiver_network_test.cpp
                                      output_identity_test.cpp version_mix_test.cpp assist_partition_test.cpp
              DEPS ldrn_server_archive ldrn_proto ldrn_rinex ldrn_solution PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
add_dependencies(dds_network_test ldrn_server ldrn_station ldrn_rover_live_bin ldrn_rover ldrn_sim_app ldrn_ifgen_app)
# The rover's receiver on IF over DDS (a binary of its own: built without the others' programs).
ldrn_dds_test(dds_rover_receiver_test SOURCES rover_receiver_test.cpp DEPS ldrn_proto PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
add_dependencies(dds_rover_receiver_test ldrn_server ldrn_station ldrn_rover_live_bin ldrn_sim_app)

# Benchmark programs (not tests): latency station -> server -> rover, and a load run.
add_library(ldrn_dds_bench STATIC bench/bench_common.cpp)
target_compile_options(ldrn_dds_bench PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_dds_bench PUBLIC ldrn_proto ldrn_metrics PkgConfig::HTTPLIB nlohmann_json::nlohmann_json fmt::fmt)
target_include_directories(ldrn_dds_bench PUBLIC ${PROJECT_SOURCE_DIR})
foreach(b latency load)
  add_executable(ldrn_bench_${b} bench/${b}_main.cpp)
  target_compile_options(ldrn_bench_${b} PRIVATE ${LDRN_WARNINGS})
  target_link_libraries(ldrn_bench_${b} PRIVATE ldrn_dds_bench CLI11::CLI11)
  add_dependencies(ldrn_bench_${b} ldrn_server)
endforeach()

# DDS Security end to end (deploy/security/check.sh: network.sh --secure and three rogue
# stations) on the build's programs (the ones dds_network_test depends on), ~32 s; leases its
# own DDS domain.
if(BUILD_TESTING)
  add_test(NAME dds_security_test COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/security/check.sh --bin ${CMAKE_BINARY_DIR}/bin
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(dds_security_test PROPERTIES LABELS dds TIMEOUT 120)
endif()
