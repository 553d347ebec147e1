# Cross-module tests: end-to-end runs on real data (bundled excerpt + ../shared/data).
ldrn_test(e2e_rtk_test SOURCES e2e/rtk_real_data_test.cpp
          DEPS ldrn_rover_app ldrn_metrics ldrn_rinex ldrn_solution LABELS scenario)
add_subdirectory(netns)
# Golden outputs (tests/golden/README.md): reruns tests/golden/run.sh with the built binaries.
ldrn_test(golden_test SOURCES golden/golden_test.cpp
          DEPS ldrn_solution ldrn_gnss nlohmann_json::nlohmann_json LABELS scenario)
target_compile_definitions(golden_test PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           LDRN_BIN_DIR="$<TARGET_FILE_DIR:ldrn_eval>")
add_dependencies(golden_test ldrn_rover ldrn_eval ldrn_sim_app)
# The paper's Table 1 on urban-core-drive (issue 10, Show 3): deploy/experiment.sh table1, short
# (scenario) and full (slow), against tests/golden/table1_urban_{short,full}.csv.
ldrn_test(table1_test SOURCES golden/table1_test.cpp LABELS scenario)
ldrn_test(table1_full_test SOURCES golden/table1_test.cpp LABELS slow)
target_compile_definitions(table1_full_test PRIVATE LDRN_TABLE1_FULL=1)
# The paper's Table-2 protocol (issue 10): rnx2rtkp beside the baseline row, our tests tightened
# until P_F <= RTKLIB's (deploy/experiment.sh table2, short; skips without rnx2rtkp).
ldrn_test(table2_test SOURCES golden/table2_test.cpp DEPS nlohmann_json::nlohmann_json LABELS scenario)
foreach(t table1_test table1_full_test table2_test)
  target_compile_definitions(${t} PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LDRN_BIN_DIR="$<TARGET_FILE_DIR:ldrn_eval>")
  add_dependencies(${t} ldrn_rover ldrn_eval ldrn_sim_app)
endforeach()
# The software receiver on simulated IF against the simulator's truth (tests/receiver).
ldrn_test(receiver_sim_test SOURCES receiver/receiver_sim_test.cpp DEPS ldrn_sdr_receiver ldrn_ifgen LABELS scenario)
target_compile_definitions(receiver_sim_test PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ldrn_test(receiver_low_doppler_test SOURCES receiver/receiver_low_doppler_test.cpp DEPS ldrn_sdr_receiver ldrn_ifgen LABELS scenario)
target_compile_definitions(receiver_low_doppler_test PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ldrn_test(receiver_ephemeris_test SOURCES receiver/receiver_ephemeris_test.cpp DEPS ldrn_sdr_receiver ldrn_station_frontend ldrn_ifgen ldrn_sim_navsym LABELS slow)
target_compile_definitions(receiver_ephemeris_test PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The other signal families (Galileo E1 B+C, SBAS L1, GPS L2C on a second band) on simulated IF.
foreach(t receiver_e1_sim_test receiver_sbas_sim_test receiver_sbas_false_lock_sim_test receiver_l2c_sim_test)
  ldrn_test(${t} SOURCES receiver/${t}.cpp DEPS ldrn_sdr_receiver ldrn_ifgen LABELS scenario)
  target_compile_definitions(${t} PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# Data wipeoff (issue 10): no source = the golden RINEX; known symbols against Costas; fallback.
ldrn_test(receiver_wipeoff_sim_test SOURCES receiver/receiver_wipeoff_sim_test.cpp DEPS ldrn_sdr_receiver ldrn_ifgen ldrn_rinex LABELS scenario)
target_compile_definitions(receiver_wipeoff_sim_test PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The rover's SBAS wipeoff with its samples on the network's clock (rover/live/receiver_rover_source.hpp).
ldrn_test(rover_sbas_network_clock_test SOURCES receiver/rover_sbas_network_clock_test.cpp DEPS ldrn_rover_live ldrn_ifgen LABELS scenario)
target_compile_definitions(rover_sbas_network_clock_test PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The assisted anchor (issue 10): channels dated from the receiver's solution, verified by telemetry.
ldrn_test(receiver_assisted_anchor_sim_test SOURCES receiver/receiver_assisted_anchor_sim_test.cpp DEPS ldrn_sdr_receiver ldrn_ifgen LABELS scenario)
target_compile_definitions(receiver_assisted_anchor_sim_test PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ldrn_test(receiver_reacquisition_sim_test SOURCES receiver/receiver_reacquisition_sim_test.cpp DEPS ldrn_sdr_receiver ldrn_ifgen LABELS scenario)
target_compile_definitions(receiver_reacquisition_sim_test PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ldrn_test(receiver_families_ephemeris_test SOURCES receiver/receiver_families_ephemeris_test.cpp DEPS ldrn_sdr_receiver ldrn_ifgen LABELS slow)
target_compile_definitions(receiver_families_ephemeris_test PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The receiver's telemetry decoders on the simulator's symbol streams.
ldrn_test(telemetry_sim_symbols_test SOURCES telemetry/sim_symbols_test.cpp
          DEPS ldrn_sdr_telemetry ldrn_sim_navsym ldrn_nav LABELS unit)
ldrn_test(receiver_real_data_test SOURCES receiver/receiver_real_data_test.cpp DEPS ldrn_sdr_receiver ldrn_sdr_io LABELS scenario)
ldrn_test(station_receiver_source_test SOURCES receiver/station_receiver_source_test.cpp
          DEPS ldrn_station_frontend ldrn_ifgen LABELS unit)
target_compile_definitions(station_receiver_source_test PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# ldrn_station's RTCM push (NTRIP server role) into the server's caster on loopback, pulled back.
ldrn_test(station_push_test SOURCES ntrip/station_push_test.cpp
          DEPS ldrn_station_push ldrn_server_ntrip_service ldrn_rinex ldrn_nav LABELS unit)
target_include_directories(station_push_test SYSTEM PRIVATE ${ASIO_INCLUDE_DIR})
target_compile_definitions(station_push_test PRIVATE ASIO_STANDALONE ASIO_NO_DEPRECATED)
