# ldrn_library(NAME SOURCES ... DEPS ...): a static library with project warnings.
function(ldrn_library name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${A_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${LDRN_WARNINGS})
  target_link_libraries(${name} PUBLIC ${A_DEPS})
endfunction()

# ldrn_test_executable(NAME SOURCES...): a test binary's target. With -DBUILD_TESTING=OFF (a
# packager's or CI's Release build of libraries and programs only) it still exists, so
# add_dependencies and target_* calls on it work, but it is left out of the default build.
function(ldrn_test_executable name)
  if(BUILD_TESTING)
    add_executable(${name} ${ARGN})
  else()
    add_executable(${name} EXCLUDE_FROM_ALL ${ARGN})
  endif()
endfunction()

# ldrn_test(NAME SOURCES ... DEPS ... LABELS label): a GoogleTest binary, discovered by ctest.
# One label per binary (unit|property|scenario|dds|slow): gtest_discover_tests (CMake 3.25) splits a
# list of labels into separate properties, so split binaries rather than pass several.
# Tests run from the source dir so relative paths to tests/data work; the shared
# data directory is passed as LDRN_SHARED_DATA (tests skip when it is absent).
set(LDRN_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "shared real data")
function(ldrn_test name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT A_LABELS)
    set(A_LABELS unit)
  endif()
  ldrn_test_executable(${name} ${A_SOURCES})
  target_compile_options(${name} PRIVATE ${LDRN_WARNINGS})
  # GCC 12 at -O3 (deploy/test.sh's Release build) warns inside libstdc++'s own std::string code
  # inlined into tests that assign and build strings: -Wrestrict in basic_string::replace (GCC
  # bug 105329) and -Wmaybe-uninitialized on a struct's string members (common/ntrip/tests/
  # push_test.cpp). False positives in the standard library's inlined code, not in ours; the
  # libraries and programs keep both warnings (as errors in test.sh and CI).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${name} PRIVATE -Wno-restrict -Wno-maybe-uninitialized)
  endif()
  target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT BUILD_TESTING)
    return()
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS "${A_LABELS}"
               ENVIRONMENT "LDRN_SHARED_DATA=${LDRN_SHARED_DATA}"
    DISCOVERY_TIMEOUT 30)
endfunction()
