# The central estimator of hybrid vector tracking (pure: Eigen + the nav library's satellite states).
ldrn_library(ldrn_sdr_vector_tracking SOURCES vector_filter.cpp DEPS ldrn_nav ldrn_gnss Eigen3::Eigen)
ldrn_test(sdr_vector_filter_test SOURCES tests/vector_filter_test.cpp DEPS ldrn_sdr_vector_tracking LABELS unit)
