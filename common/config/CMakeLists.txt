# ldrn_config: the one strict TOML reader (toml_table.hpp), used by every config/ module.
ldrn_library(ldrn_config SOURCES toml_table.cpp DEPS ldrn_gnss fmt::fmt PkgConfig::TOMLPP)
ldrn_test(config_test SOURCES tests/toml_table_test.cpp DEPS ldrn_config LABELS unit)
