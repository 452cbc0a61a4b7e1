# Google Benchmark executables: bench_<name>.cpp -> build/bin/bench_<name>. Not run by ctest.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${_benches})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rigcal::pipeline rigcal::io rigcal::sim rigcal::search benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE RIGCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RIGCAL_SHARED_DATA_DIR="${RIGCAL_SHARED_DATA_DIR}")
  rigcal_warnings(${name})
endforeach()
# The k-d tree benchmark's baseline is PCL's KdTreeFLANN itself.
target_link_libraries(bench_nearest_neighbors PRIVATE ${PCL_LIBRARIES})
target_include_directories(bench_nearest_neighbors SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(bench_nearest_neighbors PRIVATE ${PCL_DEFINITIONS})
