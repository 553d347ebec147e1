# Benchmarks run as scripts against peers (realdata: ldrn_rover vs rnx2rtkp on ../shared/data).
add_subdirectory(realdata)
# The load run of one server with 1000 stations (DDS on loopback).
add_subdirectory(load)
