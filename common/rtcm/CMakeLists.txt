ldrn_library(ldrn_rtcm SOURCES crc24q.cpp bits.cpp frame.cpp station.cpp msm_signals.cpp msm.cpp msm_obs.cpp stream.cpp
             ephemeris.cpp DEPS ldrn_gnss ldrn_nav fmt::fmt)
ldrn_test(rtcm_test SOURCES tests/crc24q_test.cpp tests/bits_test.cpp tests/frame_test.cpp
          tests/station_test.cpp tests/msm_test.cpp tests/msm_obs_test.cpp tests/ephemeris_test.cpp
          tests/fuzz_regression_test.cpp fuzz/rtcm_fuzz_body.cpp
          DEPS ldrn_rtcm LABELS unit)
ldrn_test(rtcm_interop_test SOURCES tests/convbin_test.cpp tests/stream_test.cpp DEPS ldrn_rtcm ldrn_rinex ldrn_nav LABELS unit)

# libFuzzer target and its seed writer (top-level LDRN_FUZZ; run with deploy/fuzz/run.sh rtcm).
if(LDRN_FUZZ)
  add_executable(fuzz_rtcm fuzz/rtcm_fuzz.cpp fuzz/rtcm_fuzz_body.cpp)
  target_compile_options(fuzz_rtcm PRIVATE ${LDRN_WARNINGS})
  target_link_options(fuzz_rtcm PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_rtcm PRIVATE ldrn_rtcm)
  add_executable(rtcm_fuzz_seeds fuzz/rtcm_fuzz_seeds.cpp)
  target_link_libraries(rtcm_fuzz_seeds PRIVATE ldrn_rtcm ldrn_nav)
endif()
