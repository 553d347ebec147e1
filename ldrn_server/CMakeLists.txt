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
ldrn_library(ldrn_server_aggregate SOURCES aggregate/aggregate.cpp DEPS ldrn_proto fmt::fmt)
ldrn_library(ldrn_server_http SOURCES http/status_http.cpp DEPS ldrn_gnss fmt::fmt nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)
ldrn_library(ldrn_server_node SOURCES app/server_node.cpp
             DEPS ldrn_server_config ldrn_server_archive ldrn_server_aggregate ldrn_server_http ldrn_proto
                  nlohmann_json::nlohmann_json fmt::fmt)
add_executable(ldrn_server app/main.cpp)
target_compile_options(ldrn_server PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_server PRIVATE ldrn_server_node CLI11::CLI11)

ldrn_test(server_test SOURCES tests/archive_test.cpp tests/archive_writer_test.cpp tests/obs_codec_test.cpp tests/aggregate_test.cpp tests/server_config_test.cpp
          DEPS ldrn_server_archive ldrn_server_aggregate ldrn_server_config LABELS unit)

# Archive write throughput benchmark (a program, not a test): build/bin/bench_archive.
add_executable(bench_archive archive/bench_archive.cpp)
target_compile_options(bench_archive PRIVATE ${LDRN_WARNINGS})
target_link_libraries(bench_archive PRIVATE ldrn_server_archive ldrn_rinex benchmark::benchmark fmt::fmt)
