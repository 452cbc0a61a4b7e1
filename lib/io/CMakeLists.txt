# rigcal::io - point files, config, results, images, report. PCL, yaml-cpp and OpenCV stay PRIVATE:
# no third-party type appears in a header that other code includes.
add_library(rigcal_io INTERFACE)
add_library(rigcal::io ALIAS rigcal_io)
target_link_libraries(rigcal_io INTERFACE rigcal::core)
