add_subdirectory(rtk)
