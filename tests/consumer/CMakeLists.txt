# A project that uses an installed rigcal the way a vehicle set-up tool would: find_package, link
# rigcal::pipeline (and rigcal::sim for a capture to calibrate), calibrate in memory.
cmake_minimum_required(VERSION 3.22)
project(rigcal_consumer LANGUAGES C CXX)
find_package(rigcal 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE rigcal::pipeline rigcal::sim)
