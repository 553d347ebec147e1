include(embed_data.cmake)
ldrn_library(ldrn_sdr SOURCES codes.cpp sha256.cpp ${CMAKE_CURRENT_BINARY_DIR}/code_tables_data.cpp
             DEPS ldrn_gnss)
ldrn_test(sdr_codes_test SOURCES tests/codes_test.cpp DEPS ldrn_sdr LABELS unit)
