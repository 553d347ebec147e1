# Multi-host network test in Linux network namespaces (needs root; skipped with 77 otherwise).
add_test(NAME netns_multi_host
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh ${CMAKE_BINARY_DIR}/bin
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(netns_multi_host PROPERTIES LABELS slow SKIP_RETURN_CODE 77 TIMEOUT 300)
