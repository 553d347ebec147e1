# ldrn_antex: ANTEX 1.4 receiver antenna calibrations and elevation PCV tables (see antex.hpp).
ldrn_library(ldrn_antex SOURCES antex_reader.cpp antenna_model.cpp elevation_pcv.cpp DEPS ldrn_gnss)
ldrn_test(antex_test
  SOURCES tests/antex_reader_test.cpp tests/antenna_model_test.cpp tests/elevation_pcv_test.cpp
  DEPS ldrn_antex LABELS unit)
