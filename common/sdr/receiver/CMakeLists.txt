ldrn_library(ldrn_sdr_receiver SOURCES observables.cpp receiver.cpp
             DEPS ldrn_sdr_channel ldrn_sdr_telemetry ldrn_sdr_vector_tracking ldrn_sdr ldrn_nav ldrn_gnss)
# Streams (open, align, pace, scale) and strict real time (latency, overruns, load shedding).
ldrn_library(ldrn_sdr_receiver_io SOURCES streams.cpp realtime.cpp DEPS ldrn_sdr_receiver ldrn_sdr_io)
ldrn_test(sdr_receiver_realtime_test SOURCES tests/realtime_test.cpp DEPS ldrn_sdr_receiver_io LABELS unit)
