cmake_minimum_required(VERSION 3.22)
project(rigcal VERSION 0.1.0 LANGUAGES C CXX)  # C: PCL -> VTK -> MPI::MPI_C needs it

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  message(STATUS "No build type given: rigcal builds Release by default (pass -DCMAKE_BUILD_TYPE to change)")
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warnings as errors for rigcal's own targets; CI turns this on (.ci/run exports CI=true).
if(DEFINED ENV{CI})
  set(_rigcal_werror_default ON)
else()
  set(_rigcal_werror_default OFF)
endif()
option(RIGCAL_WERROR "Treat warnings as errors in rigcal targets" ${_rigcal_werror_default})
option(RIGCAL_BUILD_TESTS "Build rigcal tests and benchmarks" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(PCL REQUIRED COMPONENTS common io kdtree search registration features filters)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

# rigcal_warnings(<target>): our warning set, only on our own targets.
function(rigcal_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(RIGCAL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# rigcal_library(<name> DEPS <public deps...> PRIVATE_DEPS <private deps...>): a library target
# rigcal_<name> with alias rigcal::<name> from every .cpp below lib/<name> (INTERFACE while empty).
function(rigcal_library name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB_RECURSE _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(_src)
    add_library(rigcal_${name} STATIC ${_src})
    target_include_directories(rigcal_${name} PUBLIC ${PROJECT_SOURCE_DIR}/lib)
    target_link_libraries(rigcal_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    rigcal_warnings(rigcal_${name})
  else()
    add_library(rigcal_${name} INTERFACE)
    target_include_directories(rigcal_${name} INTERFACE ${PROJECT_SOURCE_DIR}/lib)
    target_link_libraries(rigcal_${name} INTERFACE ${ARG_DEPS})
  endif()
  add_library(rigcal::${name} ALIAS rigcal_${name})
endfunction()

add_subdirectory(lib)
add_subdirectory(apps)

if(RIGCAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests)
endif()
