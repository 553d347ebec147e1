ldrn_library(ldrn_gnss SOURCES time.cpp frames.cpp ids.cpp DEPS Eigen3::Eigen)
ldrn_test(gnss_test SOURCES tests/time_test.cpp tests/frames_test.cpp tests/ids_test.cpp DEPS ldrn_gnss LABELS unit)
