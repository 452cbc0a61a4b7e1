# The Python module `rigcal` (pybind11 from Debian): load a config and its capture, build a capture
# from numpy arrays, calibrate it, read the result as numpy arrays and dicts (docs/python.md).
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 REQUIRED CONFIG)
pybind11_add_module(rigcal_python MODULE rigcal_module.cpp)
set_target_properties(rigcal_python PROPERTIES OUTPUT_NAME rigcal
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(rigcal_python PRIVATE rigcal::pipeline rigcal::io)
rigcal_warnings(rigcal_python)
install(TARGETS rigcal_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages COMPONENT python)
