# ldrn_metrics: the scorer behind ldrn_eval (DESIGN.md section 5); see scorer.hpp.
ldrn_library(ldrn_metrics SOURCES percentile.cpp scorer.cpp integer_check.cpp DEPS ldrn_gnss ldrn_solution)
ldrn_test(metrics_test SOURCES tests/percentile_test.cpp tests/scorer_test.cpp tests/integer_check_test.cpp
          DEPS ldrn_metrics LABELS unit)
