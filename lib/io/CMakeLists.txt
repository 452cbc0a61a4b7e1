# rigcal::io - point files, config, results, images, report. PCL, yaml-cpp and OpenCV stay PRIVATE:
# no third-party type appears in a header that other code includes.
rigcal_library(io DEPS rigcal::core
  PRIVATE_DEPS ${PCL_LIBRARIES} yaml-cpp ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
if(TARGET rigcal_io)
  get_target_property(_type rigcal_io TYPE)
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(rigcal_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
    target_compile_definitions(rigcal_io PRIVATE ${PCL_DEFINITIONS})
  endif()
endif()
