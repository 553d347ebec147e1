# ldrn_rover_live: the rover's live mode over DDS. app/live_cmd.cpp (its command line) is part of
# this library. `ldrn_rover live ARGS` execs the ldrn_rover_live binary (rover/app/main.cpp says why),
# so ldrn_rover does not link this library and depends on the binary being built beside it.
ldrn_library(ldrn_rover_live SOURCES live_config.cpp rinex_rover_source.cpp receiver_rover_source.cpp rover_live.cpp solution_msg.cpp station_choice.cpp ../app/live_cmd.cpp
             DEPS ldrn_source ldrn_source_receiver ldrn_sdr_config ldrn_rover_config ldrn_rover_output ldrn_rover_assist ldrn_navcodec ldrn_rtk ldrn_rinex ldrn_nav ldrn_solution ldrn_proto fmt::fmt CLI11::CLI11)
add_executable(ldrn_rover_live_bin live_main.cpp)
set_target_properties(ldrn_rover_live_bin PROPERTIES OUTPUT_NAME ldrn_rover_live)
target_compile_options(ldrn_rover_live_bin PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_rover_live_bin PRIVATE ldrn_rover_live CLI11::CLI11)
add_dependencies(ldrn_rover ldrn_rover_live_bin)
ldrn_test(rover_live_config_test SOURCES tests/live_config_test.cpp tests/solution_msg_test.cpp tests/rinex_rover_source_test.cpp tests/receiver_rover_source_test.cpp tests/station_choice_test.cpp DEPS ldrn_rover_live LABELS unit)
# Cross-module DDS tests (tests/dds) need every network program; they are added from here, the
# last of the network modules to be configured.
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/dds ${CMAKE_BINARY_DIR}/tests/dds)
