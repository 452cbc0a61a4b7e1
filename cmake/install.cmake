# `cmake --install`: the product libraries, their rigcal/ headers and the rigcal binary, with
# rigcalConfig.cmake exporting rigcal::core, search, io, sim, pipeline (find_package(rigcal)).
# CPack turns the same install into a Debian package (cpack -G DEB).
set(RIGCAL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rigcal)
install(EXPORT rigcalTargets NAMESPACE rigcal:: DESTINATION ${RIGCAL_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/rigcalConfig.cmake.in
  ${PROJECT_BINARY_DIR}/rigcalConfig.cmake INSTALL_DESTINATION ${RIGCAL_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rigcalConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rigcalConfig.cmake ${PROJECT_BINARY_DIR}/rigcalConfigVersion.cmake
        DESTINATION ${RIGCAL_CMAKE_DIR} COMPONENT dev)

set(CPACK_PACKAGE_NAME rigcal)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "rigcal")
set(CPACK_PACKAGE_CONTACT "rigcal maintainers <rigcal@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Target-free extrinsic calibration of multi-lidar rigs")
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL OFF)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Runtime and development dependencies as Debian package names (the libraries are static; their
# private dependencies are still needed to link a consumer and to run the binary).
set(CPACK_DEBIAN_PACKAGE_DEPENDS
  "libeigen3-dev, libceres-dev, libpcl-dev, libopencv-dev, libyaml-cpp-dev, libspdlog-dev, nlohmann-json3-dev")
set(CPACK_PACKAGE_INSTALL_DIRECTORY rigcal)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
