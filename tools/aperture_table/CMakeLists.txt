# ldrn_aperture_table: generator of the fixed-failure-rate difference-test table.
find_package(Threads REQUIRED)
add_executable(ldrn_aperture_table main.cpp)
target_compile_options(ldrn_aperture_table PRIVATE ${LDRN_WARNINGS})
target_link_libraries(ldrn_aperture_table PRIVATE ldrn_rtk_numerics CLI11::CLI11 Threads::Threads)
