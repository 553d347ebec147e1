ldrn_library(ldrn_sdr_io SOURCES sample_format.cpp sigmf_meta.cpp byte_stream.cpp sample_source.cpp pacing.cpp align.cpp
             DEPS ldrn_gnss nlohmann_json::nlohmann_json)
ldrn_test(sdr_io_test SOURCES tests/sigmf_meta_test.cpp tests/sample_source_test.cpp tests/pacing_test.cpp
          tests/align_test.cpp DEPS ldrn_sdr_io LABELS unit)
# Reads what the project's IF generator writes (sim/ifgen sigmf_meta_json).
ldrn_test(sdr_io_ifgen_test SOURCES tests/ifgen_roundtrip_test.cpp DEPS ldrn_sdr_io ldrn_ifgen LABELS unit)
# and what ldrn_ifgen --out - writes to a pipe (sim/ is configured after common/: names resolve late).
add_dependencies(sdr_io_ifgen_test ldrn_ifgen_app)
target_compile_definitions(sdr_io_ifgen_test PRIVATE LDRN_IFGEN_BIN="$<TARGET_FILE:ldrn_ifgen_app>")
