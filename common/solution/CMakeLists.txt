# ldrn_solution: RTKLIB .pos files, NMEA GGA, truth trajectory files (see the headers).
ldrn_library(ldrn_solution SOURCES pos_file.cpp nmea.cpp truth_file.cpp DEPS ldrn_gnss)
ldrn_test(solution_test SOURCES tests/pos_file_test.cpp tests/nmea_test.cpp tests/truth_file_test.cpp
          DEPS ldrn_solution nlohmann_json::nlohmann_json LABELS unit)
