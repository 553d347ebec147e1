# simulator: see sim/README.md
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ifgen/CMakeLists.txt)
  add_subdirectory(ifgen)
endif()
