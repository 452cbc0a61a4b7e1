# rigcal::core - the mathematics. Eigen only: no I/O, no PCL/YAML/OpenCV, no globals, no printing.
rigcal_library(core DEPS Eigen3::Eigen Threads::Threads)
# The version comes from project(VERSION): rigcal/version.h is generated into the build tree.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/rigcal/version.h @ONLY)
target_include_directories(rigcal_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
rigcal_install_library(core)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/rigcal/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rigcal COMPONENT dev)
