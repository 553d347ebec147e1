# simulator: see sim/README.md
# ldrn_sim: scenario (TOML), city model and ray tests, route, stations, sky, observation model,
# writers (RINEX, truth, visibility, manifest) and the run/stats drivers.
# The data symbols each satellite transmits (codecs) and the symbol log writer: used by the
# observation-level run (nav_symbols.txt) and the IF generator.
ldrn_library(ldrn_sim_navsym SOURCES navsym/nav_symbols.cpp DEPS ldrn_navcodec ldrn_nav fmt::fmt)
ldrn_library(ldrn_sim
  SOURCES scenario/scenario_loader.cpp city/city.cpp route/route.cpp sky/sky.cpp
          obs/error_models.cpp obs/observer.cpp output/writers.cpp run/run.cpp
          receiver_model/receiver_calibration.cpp receiver_model/calibration_stats.cpp
          receiver_model/receiver_behaviour.cpp
  DEPS ldrn_sim_navsym ldrn_gnss ldrn_nav ldrn_rinex ldrn_antex ldrn_solution ldrn_config fmt::fmt
       nlohmann_json::nlohmann_json)
# ${LDRN_SIM_DATA} in scenario paths: the inputs bundled in sim/data (no ../shared/data needed).
target_compile_definitions(ldrn_sim PRIVATE LDRN_SIM_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ifgen/CMakeLists.txt)
  add_subdirectory(ifgen)
endif()

# The app calls the IF helper's generator (sim/ifgen) when it is part of the build.
add_executable(ldrn_sim_app app/main.cpp)
set_target_properties(ldrn_sim_app PROPERTIES OUTPUT_NAME ldrn_sim)
target_compile_options(ldrn_sim_app PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_sim_app PRIVATE ldrn_sim CLI11::CLI11)
target_compile_definitions(ldrn_sim_app PRIVATE LDRN_SIM_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")
if(TARGET ldrn_ifgen)
  target_sources(ldrn_sim_app PRIVATE app/if_run.cpp)
  target_link_libraries(ldrn_sim_app PRIVATE ldrn_ifgen)
  target_compile_definitions(ldrn_sim_app PRIVATE LDRN_SIM_HAVE_IFGEN=1)
endif()

ldrn_test(sim_scenario_test SOURCES tests/sim_dd_test.cpp tests/sim_run_test.cpp tests/sim_receiver_test.cpp
          DEPS ldrn_sim ldrn_rover_app ldrn_metrics LABELS scenario)
ldrn_test(sim_unit_test SOURCES tests/sim_unit_test.cpp DEPS ldrn_sim LABELS unit)
ldrn_test(sim_rtklib_test SOURCES tests/sim_rtklib_test.cpp DEPS ldrn_sim ldrn_metrics LABELS slow)
ldrn_test(receiver_model_test SOURCES tests/receiver_model_test.cpp DEPS ldrn_sim LABELS unit)
