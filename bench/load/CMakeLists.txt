# ldrn_bench_stations: the 1000-station load run through ldrn_server (a program, not a test;
# bench/load/README.md has the command and the measured figures).
add_executable(ldrn_bench_stations load_stations.cpp)
target_compile_options(ldrn_bench_stations PRIVATE ${LDRN_WARNINGS})
target_include_directories(ldrn_bench_stations PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ldrn_bench_stations PRIVATE ldrn_proto ldrn_metrics PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                      fmt::fmt CLI11::CLI11)
add_dependencies(ldrn_bench_stations ldrn_server)
