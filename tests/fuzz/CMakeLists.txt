# libFuzzer targets (docs/reliability.md "Fuzzing"), built when RIGCAL_FUZZ is on and the compiler
# is clang: every tests/fuzz/fuzz_<name>.cpp becomes build/bin/fuzz_<name>. The rigcal libraries
# they reach (core, io) get coverage instrumentation and ASan + UBSan; the fuzz executables link
# libFuzzer's main. scripts/fuzz.sh configures a separate clang build (build-fuzz) and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "RIGCAL_FUZZ needs clang (libFuzzer); found ${CMAKE_CXX_COMPILER_ID}: no fuzz targets. "
                  "Configure with -DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz.sh does).")
  return()
endif()

set(RIGCAL_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
foreach(lib rigcal_core rigcal_io)
  if(TARGET ${lib})
    get_target_property(_type ${lib} TYPE)
    if(NOT _type STREQUAL "INTERFACE_LIBRARY")
      target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${RIGCAL_FUZZ_SANITIZERS})
      # Every executable linking them gets the sanitizer runtimes, so the whole fuzz build links.
      target_link_options(${lib} INTERFACE ${RIGCAL_FUZZ_SANITIZERS})
    endif()
  endif()
endforeach()

file(GLOB _fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(RIGCAL_FUZZ_TARGETS "")
foreach(src ${_fuzzers})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rigcal::io)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${RIGCAL_FUZZ_SANITIZERS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer ${RIGCAL_FUZZ_SANITIZERS})
  rigcal_warnings(${name})
  list(APPEND RIGCAL_FUZZ_TARGETS ${name})
endforeach()
add_custom_target(fuzz_targets DEPENDS ${RIGCAL_FUZZ_TARGETS})
