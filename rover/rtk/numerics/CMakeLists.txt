# RTK numerics: LAMBDA integer least squares, square-root information filter, and the
# fixed-failure-rate difference test (table lookup + the simulation that builds the table).
ldrn_library(ldrn_rtk_numerics
  SOURCES lambda.cpp srif.cpp aperture.cpp aperture_sim.cpp distributions.cpp
  DEPS Eigen3::Eigen ldrn_gnss)

ldrn_test(rtk_numerics_test
  SOURCES tests/lambda_test.cpp tests/srif_test.cpp tests/aperture_test.cpp tests/distributions_test.cpp
  DEPS ldrn_rtk_numerics
  LABELS property)

add_executable(bench_lambda bench/lambda_bench.cpp)
target_compile_options(bench_lambda PRIVATE ${LDRN_WARNINGS})
target_link_libraries(bench_lambda PRIVATE ldrn_rtk_numerics benchmark::benchmark benchmark::benchmark_main)
