# ldrn_station: reference station node (RINEX replay publisher).
ldrn_library(ldrn_station_config SOURCES config/station_config.cpp DEPS ldrn_proto ldrn_config)
ldrn_library(ldrn_station_pipeline SOURCES pipeline/lnav_prediction.cpp pipeline/observed_symbols.cpp pipeline/sbas_batches.cpp pipeline/realtime_report.cpp
             DEPS ldrn_proto ldrn_nav ldrn_navcodec ldrn_sdr_receiver ldrn_source fmt::fmt)
# frontend/: where observations come from (the ObservationSource seam): the software receiver or RINEX replay.
ldrn_library(ldrn_station_frontend SOURCES frontend/rinex_replay_source.cpp frontend/receiver_source.cpp
             DEPS ldrn_source ldrn_source_receiver ldrn_station_pipeline ldrn_proto ldrn_rinex ldrn_nav ldrn_sdr_receiver_io fmt::fmt)
# push/: the NTRIP server role (the station's RTCM stream to casters); ntrip_push.cpp is the
# station's only Asio user (standalone Asio, Debian libasio-dev, header-only).
find_package(Threads REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
ldrn_library(ldrn_station_push SOURCES push/ntrip_push.cpp push/rtcm_push.cpp
             DEPS ldrn_station_config ldrn_ntrip_text ldrn_rtcm ldrn_nav fmt::fmt Threads::Threads)
target_include_directories(ldrn_station_push SYSTEM PRIVATE ${ASIO_INCLUDE_DIR})
target_compile_definitions(ldrn_station_push PRIVATE ASIO_STANDALONE ASIO_NO_DEPRECATED)
ldrn_library(ldrn_station_node SOURCES app/station_node.cpp
             DEPS ldrn_station_config ldrn_station_frontend ldrn_station_pipeline ldrn_station_push ldrn_sdr_config ldrn_proto ldrn_nav fmt::fmt)
add_executable(ldrn_station app/main.cpp)
target_compile_options(ldrn_station PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_station PRIVATE ldrn_station_node CLI11::CLI11)
ldrn_test(station_config_test SOURCES tests/station_config_test.cpp DEPS ldrn_station_config LABELS unit)
ldrn_test(station_pipeline_test SOURCES tests/lnav_prediction_test.cpp tests/observed_symbols_test.cpp tests/sbas_batches_test.cpp tests/realtime_report_test.cpp DEPS ldrn_station_pipeline LABELS unit)
ldrn_test(station_frontend_test SOURCES frontend/tests/rinex_replay_source_test.cpp DEPS ldrn_station_frontend LABELS unit)
