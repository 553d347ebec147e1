# ldrn_server: network server. archive/ is the only SQLite user; http/ the only cpp-httplib user.
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)  # Debian libcpp-httplib-dev (compiled library)
ldrn_library(ldrn_server_config SOURCES config/server_config.cpp DEPS ldrn_proto ldrn_config)
ldrn_library(ldrn_server_archive SOURCES archive/archive.cpp archive/archive_writer.cpp
             DEPS ldrn_proto ldrn_nav SQLite::SQLite3 fmt::fmt Threads::Threads)
ldrn_library(ldrn_server_aggregate SOURCES aggregate/aggregate.cpp DEPS ldrn_proto fmt::fmt)
ldrn_library(ldrn_server_http SOURCES http/status_http.cpp DEPS ldrn_gnss fmt::fmt nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)
ldrn_library(ldrn_server_node SOURCES app/server_node.cpp
             DEPS ldrn_server_config ldrn_server_archive ldrn_server_aggregate ldrn_server_http ldrn_proto
                  nlohmann_json::nlohmann_json fmt::fmt)
add_executable(ldrn_server app/main.cpp)
target_compile_options(ldrn_server PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_server PRIVATE ldrn_server_node CLI11::CLI11)

ldrn_test(server_test SOURCES tests/archive_test.cpp tests/archive_writer_test.cpp tests/aggregate_test.cpp tests/server_config_test.cpp
          DEPS ldrn_server_archive ldrn_server_aggregate ldrn_server_config LABELS unit)

# Archive write throughput benchmark (a program, not a test): build/bin/bench_archive.
add_executable(bench_archive archive/bench_archive.cpp)
target_compile_options(bench_archive PRIVATE ${LDRN_WARNINGS})
target_link_libraries(bench_archive PRIVATE ldrn_server_archive benchmark::benchmark fmt::fmt)
