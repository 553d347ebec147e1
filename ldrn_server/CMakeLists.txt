# ldrn_server: network server. archive/ is the only SQLite user; http/ the only cpp-httplib user.
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)  # Debian libcpp-httplib-dev (compiled library)
ldrn_library(ldrn_server_config SOURCES config/server_config.cpp DEPS ldrn_proto ldrn_config)
ldrn_library(ldrn_server_archive SOURCES archive/archive.cpp archive/archive_writer.cpp archive/obs_codec.cpp
             archive/obs_sql.cpp archive/export_rinex.cpp archive/archive_tool.cpp
             DEPS ldrn_proto ldrn_nav ldrn_rinex SQLite::SQLite3 fmt::fmt Threads::Threads)
# The obs_signals table-valued function as a loadable extension for the sqlite3 shell
# (`.load build/lib/libldrn_obs_sql`, archive/obs_sql.hpp): the codec and the signal ids compiled in.
add_library(ldrn_obs_sql MODULE archive/obs_sql.cpp archive/obs_codec.cpp ${PROJECT_SOURCE_DIR}/common/gnss/ids.cpp)
target_compile_definitions(ldrn_obs_sql PRIVATE LDRN_OBS_SQL_LOADABLE)
target_compile_options(ldrn_obs_sql PRIVATE ${LDRN_WARNINGS})
target_include_directories(ldrn_obs_sql PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ldrn_obs_sql PRIVATE fmt::fmt Eigen3::Eigen)
set_target_properties(ldrn_obs_sql PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                      POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
ldrn_library(ldrn_server_aggregate SOURCES aggregate/aggregate.cpp aggregate/fusion_collector.cpp DEPS ldrn_proto fmt::fmt)
ldrn_library(ldrn_server_http SOURCES http/status_http.cpp DEPS ldrn_gnss fmt::fmt nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)
# ntrip/: the NTRIP caster. protocol/users/mount_stream/upload are pure; caster.cpp is the only
# Asio user (standalone Asio, Debian libasio-dev, header-only) and, with users.cpp, the OpenSSL user.
find_package(OpenSSL REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
ldrn_library(ldrn_server_ntrip_protocol SOURCES ntrip/protocol.cpp ntrip/users.cpp ntrip/mount_stream.cpp ntrip/upload.cpp
             DEPS ldrn_gnss ldrn_rtcm ldrn_nav ldrn_ntrip_text fmt::fmt OpenSSL::Crypto)
ldrn_library(ldrn_server_ntrip SOURCES ntrip/caster.cpp DEPS ldrn_server_ntrip_protocol OpenSSL::SSL OpenSSL::Crypto Threads::Threads)
target_include_directories(ldrn_server_ntrip SYSTEM PRIVATE ${ASIO_INCLUDE_DIR})
target_compile_definitions(ldrn_server_ntrip PRIVATE ASIO_STANDALONE ASIO_NO_DEPRECATED)
ldrn_library(ldrn_server_ntrip_service SOURCES ntrip/ntrip_service.cpp DEPS ldrn_server_ntrip ldrn_server_config ldrn_proto fmt::fmt)
ldrn_test(ntrip_service_test SOURCES ntrip/tests/service_test.cpp DEPS ldrn_server_ntrip_service ldrn_rinex LABELS unit)
target_include_directories(ntrip_service_test SYSTEM PRIVATE ${ASIO_INCLUDE_DIR})
target_compile_definitions(ntrip_service_test PRIVATE ASIO_STANDALONE ASIO_NO_DEPRECATED)
ldrn_library(ldrn_server_node SOURCES app/server_node.cpp
             DEPS ldrn_server_config ldrn_server_archive ldrn_server_aggregate ldrn_server_http ldrn_proto
                  ldrn_server_ntrip_service nlohmann_json::nlohmann_json fmt::fmt)
add_executable(ldrn_server app/main.cpp)
target_compile_options(ldrn_server PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_server PRIVATE ldrn_server_node CLI11::CLI11)

ldrn_test(server_test SOURCES tests/archive_test.cpp tests/archive_writer_test.cpp tests/obs_codec_test.cpp tests/aggregate_test.cpp tests/fusion_collector_test.cpp tests/server_config_test.cpp
          DEPS ldrn_server_archive ldrn_server_aggregate ldrn_server_config LABELS unit)

ldrn_test(ntrip_test SOURCES ntrip/tests/protocol_test.cpp ntrip/tests/users_test.cpp ntrip/tests/mount_stream_test.cpp
          ntrip/tests/upload_test.cpp ntrip/tests/fuzz_regression_test.cpp ntrip/fuzz/ntrip_fuzz_body.cpp
          DEPS ldrn_server_ntrip_protocol ldrn_rinex LABELS unit)
# libFuzzer target of the caster's input (top-level LDRN_FUZZ; run with deploy/fuzz/run.sh ntrip).
if(LDRN_FUZZ)
  add_executable(fuzz_ntrip ntrip/fuzz/ntrip_fuzz.cpp ntrip/fuzz/ntrip_fuzz_body.cpp)
  target_compile_options(fuzz_ntrip PRIVATE ${LDRN_WARNINGS})
  target_link_options(fuzz_ntrip PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_ntrip PRIVATE ldrn_server_ntrip_protocol)
endif()
ldrn_test(ntrip_caster_test SOURCES ntrip/tests/caster_test.cpp DEPS ldrn_server_ntrip LABELS unit)
target_include_directories(ntrip_caster_test SYSTEM PRIVATE ${ASIO_INCLUDE_DIR})
target_compile_definitions(ntrip_caster_test PRIVATE ASIO_STANDALONE ASIO_NO_DEPRECATED)

# ldrn_ntrip: users file (adduser), our RTCM -> RINEX decode, RINEX comparison (deploy/ntrip/interop.sh).
add_executable(ldrn_ntrip ntrip/tool_main.cpp)
target_compile_options(ldrn_ntrip PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_ntrip PRIVATE ldrn_server_ntrip_protocol ldrn_rinex CLI11::CLI11 fmt::fmt)

# Archive write throughput benchmark (a program, not a test): build/bin/bench_archive.
add_executable(bench_archive archive/bench_archive.cpp)
target_compile_options(bench_archive PRIVATE ${LDRN_WARNINGS})
target_link_libraries(bench_archive PRIVATE ldrn_server_archive ldrn_rinex benchmark::benchmark fmt::fmt)

# Show 2 (load.hpp): N NTRIP clients per caster, a reference and a slow-client run side by side in
# forked caster processes. Tests: 15 s (scenario) and 60 s (slow); bench_ntrip_load: 5 minutes.
ldrn_library(ldrn_server_ntrip_load SOURCES ntrip/load.cpp DEPS ldrn_server_ntrip fmt::fmt Threads::Threads)
target_include_directories(ldrn_server_ntrip_load SYSTEM PRIVATE ${ASIO_INCLUDE_DIR})
target_compile_definitions(ldrn_server_ntrip_load PRIVATE ASIO_STANDALONE ASIO_NO_DEPRECATED)
ldrn_test(ntrip_load_test SOURCES ntrip/tests/load_test.cpp DEPS ldrn_server_ntrip_load LABELS scenario)
target_compile_definitions(ntrip_load_test PRIVATE LDRN_LOAD_SECONDS=15 LDRN_LOAD_TEST=TwoHundredClientsFor15s)
ldrn_test(ntrip_load_slow_test SOURCES ntrip/tests/load_test.cpp DEPS ldrn_server_ntrip_load LABELS slow)
target_compile_definitions(ntrip_load_slow_test PRIVATE LDRN_LOAD_SECONDS=60 LDRN_LOAD_TEST=TwoHundredClientsFor60s)
add_executable(bench_ntrip_load ntrip/bench/load_main.cpp)
target_compile_options(bench_ntrip_load PRIVATE ${LDRN_WARNINGS})
target_link_libraries(bench_ntrip_load PRIVATE ldrn_server_ntrip_load CLI11::CLI11 fmt::fmt)
