# Observation sources shared by station and rover: the interface (observation_source.hpp), the
# metadata of a RINEX header (rinex_metadata.hpp), publication pacing on the network's clock
# (paced_source.hpp) and, in a library of its own, the software receiver as a source
# (receiver_source.hpp).
ldrn_library(ldrn_source SOURCES rinex_metadata.cpp paced_source.cpp DEPS ldrn_nav ldrn_rinex fmt::fmt)
ldrn_library(ldrn_source_receiver SOURCES receiver_source.cpp DEPS ldrn_source ldrn_sdr_receiver_io fmt::fmt)
ldrn_test(source_test SOURCES tests/paced_source_test.cpp DEPS ldrn_source LABELS unit)
