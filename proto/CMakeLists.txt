# proto: LDRN network messages. The IDL is compiled by idlc into C (ldrn_v1.c/.h in the build
# tree); the generated INTERFACE target would recompile ldrn_v1.c into every target linking it,
# so it is wrapped once in the static library ldrn_proto_idl.
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET ldrn_proto_idl_gen FILES idl/ldrn_v1.idl DEFAULT_EXTENSIBILITY final)
add_library(ldrn_proto_idl STATIC)
target_link_libraries(ldrn_proto_idl PRIVATE ldrn_proto_idl_gen PUBLIC CycloneDDS::ddsc)
target_include_directories(ldrn_proto_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

ldrn_library(ldrn_proto SOURCES convert.cpp qos.cpp dds.cpp
             DEPS ldrn_proto_idl ldrn_gnss ldrn_nav fmt::fmt)

ldrn_test(proto_test SOURCES tests/convert_test.cpp DEPS ldrn_proto LABELS unit)
ldrn_test(proto_dds_test SOURCES tests/loopback_test.cpp DEPS ldrn_proto LABELS dds)
