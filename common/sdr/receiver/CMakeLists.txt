ldrn_library(ldrn_sdr_receiver SOURCES observables.cpp receiver.cpp
             DEPS ldrn_sdr_channel ldrn_sdr_telemetry ldrn_sdr_vector_tracking ldrn_sdr ldrn_nav ldrn_gnss)
# Streams (open, align, pace, scale), strict real time (latency, overruns, load shedding) and the
# receiver's RINEX observation file.
ldrn_library(ldrn_sdr_receiver_io SOURCES streams.cpp realtime.cpp rinex_output.cpp DEPS ldrn_sdr_receiver ldrn_sdr_io ldrn_rinex)
ldrn_test(sdr_receiver_realtime_test SOURCES tests/realtime_test.cpp DEPS ldrn_sdr_receiver_io LABELS unit)
ldrn_test(sdr_receiver_test SOURCES tests/receiver_assistance_test.cpp DEPS ldrn_sdr_receiver LABELS unit)
target_compile_definitions(sdr_receiver_test PRIVATE LDRN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ldrn_test(sdr_reacquisition_window_test SOURCES tests/reacquisition_window_test.cpp DEPS ldrn_sdr_receiver LABELS unit)
