include(GoogleTest)

# Every tests/<label>/test_<name>.cpp is one test executable, its tests labelled <label>
# (unit, integration, realdata, slow). A test file may replace its label with a line
# `// ctest-labels: slow` near the top.
set(RIGCAL_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "shared real point clouds")

add_library(rigcal_test_support INTERFACE)
# White-box tests also see io's private headers (report_internal.h, results_tree_internal.h).
target_include_directories(rigcal_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib/io/src)
target_compile_definitions(rigcal_test_support INTERFACE
  RIGCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RIGCAL_SHARED_DATA_DIR="${RIGCAL_SHARED_DATA_DIR}"
  RIGCAL_BINARY="$<TARGET_FILE:rigcal>")
target_link_libraries(rigcal_test_support INTERFACE rigcal::pipeline rigcal::io rigcal::sim rigcal::search
  rigcal::bench GTest::gtest_main GTest::gmock)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME bag_fixtures
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/write_bags.py ${CMAKE_BINARY_DIR}/bag_fixtures)
set_tests_properties(bag_fixtures PROPERTIES FIXTURES_SETUP bag_fixtures LABELS unit)

foreach(label unit integration realdata slow)
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${label}/test_*.cpp)
  foreach(src ${_tests})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE rigcal_test_support)
    rigcal_warnings(${name})
    file(STRINGS ${src} _extra REGEX "^// ctest-labels:")
    set(_labels ${label})
    if(_extra)
      string(REGEX REPLACE "^// ctest-labels:[ ]*" "" _extra "${_extra}")
      string(REPLACE " " ";" _extra "${_extra}")
      list(APPEND _labels ${_extra})
    endif()
    add_dependencies(${name} rigcal)
    # gtest_discover_tests writes PROPERTIES unquoted into its generated script, where a list
    # of labels would become stray property names (and the whole file's tests vanish), so a test
    # carries one label: the folder's, or the one its `ctest-labels` line names (e.g. slow).
    list(GET _labels -1 _label)
    if(name MATCHES "^test_bag_")
      # The bag tests read fixtures that tests/fixtures/write_bags.py writes with independent
      # Python writers (the bag_fixtures test below; a test binary run alone writes them itself).
      target_compile_definitions(${name} PRIVATE RIGCAL_BAG_FIXTURES="${CMAKE_BINARY_DIR}/bag_fixtures"
                                 RIGCAL_PYTHON="${Python3_EXECUTABLE}")
      gtest_discover_tests(${name} PROPERTIES LABELS ${_label} FIXTURES_REQUIRED bag_fixtures DISCOVERY_TIMEOUT 60)
    else()
      gtest_discover_tests(${name} PROPERTIES LABELS ${_label} DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endforeach()

# test_bag_slices adds SQLite's own heap (sqlite3_memory_highwater) to the heap it counts.
find_package(SQLite3 REQUIRED)
target_link_libraries(test_bag_slices PRIVATE SQLite::SQLite3)

add_subdirectory(benchmarks)
option(RIGCAL_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only; scripts/fuzz.sh)" OFF)
if(RIGCAL_FUZZ)
  add_subdirectory(fuzz)
endif()

# The library as others use it (docs/architecture.md): the layering script, a find_package consumer
# against a `cmake --install` prefix in the build tree, the Debian package, the Python module.
add_test(NAME layering.includes_follow_declared_dependencies
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check-layering.py ${PROJECT_SOURCE_DIR})
add_test(NAME package.find_package_consumer_calibrates
         COMMAND ${CMAKE_COMMAND} -D BUILD_DIR=${PROJECT_BINARY_DIR} -D SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -D WORK_DIR=${PROJECT_BINARY_DIR}/consumer-test -D GENERATOR=${CMAKE_GENERATOR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
add_test(NAME package.deb_lists_binary_headers_and_config
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/check_deb.sh ${PROJECT_BINARY_DIR})
set_tests_properties(layering.includes_follow_declared_dependencies package.find_package_consumer_calibrates
                     package.deb_lists_binary_headers_and_config PROPERTIES LABELS integration)
# Both install the build tree: one at a time.
set_tests_properties(package.find_package_consumer_calibrates package.deb_lists_binary_headers_and_config
                     PROPERTIES RESOURCE_LOCK install_tree TIMEOUT 900)
if(RIGCAL_BUILD_PYTHON)
  add_test(NAME python.module_matches_cli COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/python/test_module.py)
  set_tests_properties(python.module_matches_cli PROPERTIES LABELS integration ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;RIGCAL_BINARY=$<TARGET_FILE:rigcal>;RIGCAL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
