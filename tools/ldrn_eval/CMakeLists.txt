# ldrn_eval: scores solutions against truth (see main.cpp and common/metrics/scorer.hpp).
add_executable(ldrn_eval main.cpp schedule.cpp report.cpp plots.cpp integers.cpp)
target_compile_options(ldrn_eval PRIVATE ${LDRN_WARNINGS})
target_include_directories(ldrn_eval PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ldrn_eval PRIVATE ldrn_metrics ldrn_solution ldrn_rinex CLI11::CLI11
                      fmt::fmt nlohmann_json::nlohmann_json)

ldrn_test(ldrn_eval_cli_test SOURCES tests/ldrn_eval_cli_test.cpp
          DEPS nlohmann_json::nlohmann_json LABELS unit)
target_compile_definitions(ldrn_eval_cli_test PRIVATE LDRN_EVAL_BIN="$<TARGET_FILE:ldrn_eval>")
add_dependencies(ldrn_eval_cli_test ldrn_eval)
