add_subdirectory(numerics)
ldrn_library(ldrn_rtk SOURCES double_difference.cpp engine.cpp partial_fix.cpp cn0_reference.cpp fix_confirmation.cpp fix_track.cpp phase_continuity.cpp pcv_calibration.cpp noise_calibration.cpp variance_factor.cpp
             DEPS ldrn_gnss ldrn_nav ldrn_rtk_numerics fmt::fmt)
ldrn_test(rtk_test SOURCES tests/engine_test.cpp tests/partial_fix_test.cpp tests/phase_continuity_test.cpp tests/jacobian_test.cpp tests/pcv_calibration_test.cpp
          tests/noise_calibration_test.cpp tests/screening_flags_test.cpp
          tests/cn0_reference_test.cpp tests/fix_confirmation_test.cpp tests/fix_track_test.cpp tests/variance_factor_test.cpp DEPS ldrn_rtk LABELS unit)
