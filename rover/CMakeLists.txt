add_subdirectory(rtk)
add_subdirectory(output)
ldrn_library(ldrn_rover_config SOURCES config/rtk_config.cpp config/rtk_profiles.cpp config/antennas.cpp config/aperture_config.cpp
             config/noise_model_file.cpp
             DEPS ldrn_rtk ldrn_antex ldrn_config)
ldrn_library(ldrn_rover_app SOURCES app/rtk_postprocess.cpp
             DEPS ldrn_rover_config ldrn_rover_output ldrn_rinex ldrn_solution fmt::fmt)
add_executable(ldrn_rover app/main.cpp app/calibrate_noise_cmd.cpp app/consistency_cmd.cpp app/known_position_session.cpp)
target_compile_options(ldrn_rover PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_rover PRIVATE ldrn_rover_app CLI11::CLI11)
# rover/assist: what the rover keeps of the network's assistance (navigation symbols).
# wipeoff_symbols: the held symbols as the receiver's wipeoff source (common/sdr/receiver);
# wipeoff_timing: their arrival against the receiver's look-ups (the SBAS lag's budget).
ldrn_library(ldrn_rover_assist SOURCES assist/nav_bits.cpp assist/wipeoff_symbols.cpp assist/wipeoff_timing.cpp
             DEPS ldrn_nav ldrn_sdr_channel fmt::fmt)
ldrn_test(rover_assist_test SOURCES assist/tests/nav_bits_test.cpp assist/tests/wipeoff_symbols_test.cpp
          assist/tests/wipeoff_timing_test.cpp DEPS ldrn_rover_assist LABELS unit)
ldrn_test(rover_config_test SOURCES config/tests/rtk_config_test.cpp config/tests/noise_model_file_test.cpp DEPS ldrn_rover_config LABELS unit)
add_subdirectory(live)
# `ldrn_rover calibrate-noise` on the bundled real excerpt (rover/app/calibrate_noise_cmd.cpp).
add_test(NAME calibrate_noise_bundled COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/app/tests/calibrate_noise_test.sh
         $<TARGET_FILE:ldrn_rover> WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(calibrate_noise_bundled PROPERTIES LABELS scenario TIMEOUT 120)
# `ldrn_rover live` execs ldrn_rover_live; ldrn_rover links no DDS, Highway or FFTW (rover/app/main.cpp).
add_test(NAME rover_live_exec COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/app/tests/live_exec_test.sh $<TARGET_FILE:ldrn_rover>)
set_tests_properties(rover_live_exec PROPERTIES LABELS unit TIMEOUT 30)

# libFuzzer target (top-level LDRN_FUZZ; run with deploy/fuzz/run.sh toml).
if(LDRN_FUZZ)
  add_executable(fuzz_toml config/fuzz/rtk_config_fuzz.cpp)
  target_link_options(fuzz_toml PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_toml PRIVATE ldrn_rover_config)
endif()
