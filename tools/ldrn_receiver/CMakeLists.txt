add_executable(ldrn_receiver main.cpp)
target_compile_options(ldrn_receiver PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_receiver PRIVATE ldrn_sdr_receiver_io ldrn_sdr_config ldrn_nav ldrn_navcodec CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json)
