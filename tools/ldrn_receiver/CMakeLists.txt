ldrn_library(ldrn_receiver_app_lib SOURCES rinex_output.cpp
             DEPS ldrn_sdr_receiver ldrn_sdr_config ldrn_rinex)
add_executable(ldrn_receiver main.cpp)
target_compile_options(ldrn_receiver PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_receiver PRIVATE ldrn_receiver_app_lib ldrn_sdr_receiver_io ldrn_nav CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json)
