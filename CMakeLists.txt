cmake_minimum_required(VERSION 3.22)
project(rigcal VERSION 0.1.0 LANGUAGES C CXX)  # C: PCL -> VTK -> MPI::MPI_C needs it

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Settings that belong to the top-level build only: a parent project that adds rigcal keeps its own.
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    message(STATUS "No build type given: rigcal builds Release by default (pass -DCMAKE_BUILD_TYPE to change)")
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()

# Warnings as errors for rigcal's own targets; CI turns this on (.ci/run exports CI=true).
if(DEFINED ENV{CI})
  set(_rigcal_werror_default ON)
else()
  set(_rigcal_werror_default OFF)
endif()
option(RIGCAL_WERROR "Treat warnings as errors in rigcal targets" ${_rigcal_werror_default})
option(RIGCAL_BUILD_TESTS "Build rigcal tests and benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(RIGCAL_BUILD_PYTHON "Build the pybind11 Python module (python/)" OFF)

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

# rigcal_library(<name> DEPS <public deps...> PRIVATE_DEPS <private deps...>): the library target
# rigcal_<name> (alias and exported name rigcal::<name>) from every .cpp below src/. Its public
# headers are include/rigcal/<name>/*.h; it sees only its own headers and those of the libraries it
# links, so a dependency that is not declared here does not compile. src/ may hold private headers.
function(rigcal_library name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB_RECURSE _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(rigcal_${name} STATIC ${_src})
  target_include_directories(rigcal_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(rigcal_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_features(rigcal_${name} PUBLIC cxx_std_17)
  set_target_properties(rigcal_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON
                                                  CXX_EXTENSIONS OFF)
  rigcal_warnings(rigcal_${name})
  add_library(rigcal::${name} ALIAS rigcal_${name})
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "rigcal_library(${name}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
endfunction()

# rigcal_install_library(<name>): installs the library and its rigcal/<name>/ headers into the
# exported set (bench is not installed: it is not part of the product).
function(rigcal_install_library name)
  install(TARGETS rigcal_${name} EXPORT rigcalTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          COMPONENT dev)
endfunction()

add_subdirectory(lib)
add_subdirectory(bench)
add_subdirectory(apps)
if(RIGCAL_BUILD_PYTHON)
  add_subdirectory(python)
endif()

include(cmake/install.cmake)

if(RIGCAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests)
endif()
