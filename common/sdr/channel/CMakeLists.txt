ldrn_library(ldrn_sdr_channel SOURCES tracking_channel.cpp DEPS ldrn_sdr ldrn_sdr_tracking)
# Data wipeoff against Costas on a synthetic IF (tests/synthetic_if.hpp, tests/wipeoff_harness.hpp).
ldrn_test(sdr_channel_wipeoff_test SOURCES tests/tracking_channel_wipeoff_test.cpp DEPS ldrn_sdr_channel LABELS unit)
add_executable(sdr_channel_wipeoff_sweep tests/wipeoff_sweep.cpp)
target_link_libraries(sdr_channel_wipeoff_sweep PRIVATE ldrn_sdr_channel)
ldrn_test(sdr_channel_tracking_test SOURCES tests/tracking_channel_test.cpp DEPS ldrn_sdr_channel LABELS unit)
ldrn_test(sdr_channel_false_lock_test SOURCES tests/tracking_channel_false_lock_test.cpp DEPS ldrn_sdr_channel LABELS unit)
ldrn_test(sdr_channel_outage_test SOURCES tests/tracking_channel_outage_test.cpp DEPS ldrn_sdr_channel LABELS unit)
