# ldrn_rover_output: engine epoch results -> .pos, NMEA GGA, diagnostics CSV (no DDS); the
# wording of the rover's input-skip warnings. Used by `ldrn_rover rtk` and `ldrn_rover live`.
ldrn_library(ldrn_rover_output SOURCES solution_output.cpp messages.cpp
             DEPS ldrn_rtk ldrn_solution ldrn_rinex fmt::fmt)
ldrn_test(rover_output_test SOURCES tests/solution_output_test.cpp DEPS ldrn_rover_output LABELS unit)
