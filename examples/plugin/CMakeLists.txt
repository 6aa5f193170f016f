# An outside project that adds a behaviour ("curious"), an arbiter ("hysteresis") and a metric
# ("light_visits") to the `vehicles` command as a plug-in, built against the installed package:
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<the prefix vehicles was installed into>
#   cmake --build build && ctest --test-dir build
#   vehicles --plugin build/libcurious.so list curious
cmake_minimum_required(VERSION 3.25)
project(curious VERSION 1.0.0 LANGUAGES CXX
        DESCRIPTION "A curious vehicle, a hysteresis arbiter and a light-visits metric for vehicles")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

option(CURIOUS_BUILD_TESTS "Build the unit tests (needs Catch2 2)" ON)

find_package(vehicles 0.1 REQUIRED)

# Warnings as errors for this project's own code. (Type descriptions are filled with designated
# initializers that leave defaulted members out, which -Wextra would flag.)
add_library(curious_warnings INTERFACE)
target_compile_options(curious_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror
                       -Wno-missing-field-initializers)

# The types, without the plug-in's entry point: compiled into the plug-in and into the tests.
set(curious_sources
  src/curious_behavior.cpp
  src/hysteresis.cpp
  src/light_visits.cpp
  src/register.cpp)

# libcurious.so: a MODULE library that links none of the framework's libraries (it uses the
# code of the `vehicles` command that loads it).
vehicles_add_plugin(curious ${curious_sources} src/plugin.cpp)
target_include_directories(curious PRIVATE include)
target_link_libraries(curious PRIVATE curious_warnings)

if(CURIOUS_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2 REQUIRED)
  # The same sources linked with the framework's libraries (vehicles::vehicles), so that the
  # tests register the types themselves (curious::registerTypes), without a plug-in loader.
  add_executable(curious_tests
    tests/main.cpp
    tests/test_curious.cpp
    tests/test_hysteresis.cpp
    tests/test_light_visits.cpp
    tests/test_allocation.cpp
    ${curious_sources})
  target_include_directories(curious_tests PRIVATE include)
  target_link_libraries(curious_tests PRIVATE vehicles::vehicles Catch2::Catch2 curious_warnings)
  add_test(NAME curious_tests COMMAND curious_tests)
endif()
