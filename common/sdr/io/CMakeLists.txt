ldrn_library(ldrn_sdr_io SOURCES sample_format.cpp sigmf_meta.cpp byte_stream.cpp sample_source.cpp pacing.cpp align.cpp
             DEPS ldrn_gnss nlohmann_json::nlohmann_json)
ldrn_test(sdr_io_test SOURCES tests/sigmf_meta_test.cpp tests/sample_source_test.cpp tests/pacing_test.cpp
          tests/align_test.cpp DEPS ldrn_sdr_io LABELS unit)
