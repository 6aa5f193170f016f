cmake_minimum_required(VERSION 3.25)
project(vehicles VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Behaviour-based control of Braitenberg-style robots with pluggable arbiters")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VEHICLES_WERROR "Treat warnings in the project's own code as errors" ON)
option(VEHICLES_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VEHICLES_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(VEHICLES_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(VEHICLES_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
option(VEHICLES_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, with VEHICLES_SANITIZE)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)

# Warning and sanitizer flags for the project's own targets only (never for dependencies).
add_library(vehicles_warnings INTERFACE)
# Definition structs are filled with designated initializers that leave defaulted members out
# (Box2D style), which -Wextra would flag.
target_compile_options(vehicles_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers
                       $<$<BOOL:${VEHICLES_WERROR}>:-Werror>)
if(VEHICLES_SANITIZE)
  # -O1: the sanitizers' usual level; it builds in about half the time of -O2 and still runs
  # the tests quickly.
  target_compile_options(vehicles_warnings INTERFACE -O1 -fsanitize=address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(vehicles_warnings INTERFACE -fsanitize=address,undefined)
endif()

# libFuzzer's coverage instrumentation, for the project's libraries (the fuzz targets' code
# under test); the fuzz executables alone link libFuzzer (tests/fuzz/). Every other executable
# gets the instrumentation's hooks from the sanitizer runtime, which defines them as no-ops.
add_library(vehicles_fuzz_coverage INTERFACE)
if(VEHICLES_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT VEHICLES_SANITIZE)
    message(FATAL_ERROR "VEHICLES_FUZZ needs clang (libFuzzer) and VEHICLES_SANITIZE")
  endif()
  target_compile_options(vehicles_fuzz_coverage INTERFACE -fsanitize=fuzzer-no-link)
endif()

# vehicles_module(NAME DEPS...): one static library per module folder, aliased vehicles::NAME.
# Only the listed modules are linked, so the link graph enforces the arrows of docs/architecture.md
# (Modules and the only links between them).
function(vehicles_module name)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(vehicles_${name} STATIC ${sources})
  add_library(vehicles::${name} ALIAS vehicles_${name})
  set_target_properties(vehicles_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME vehicles_${name})
  target_include_directories(vehicles_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(vehicles_${name} PUBLIC ${ARGN}
                        PRIVATE $<BUILD_INTERFACE:vehicles_warnings> $<BUILD_INTERFACE:vehicles_fuzz_coverage>)
  install(TARGETS vehicles_${name} EXPORT vehiclesTargets ARCHIVE DESTINATION lib)
  install(DIRECTORY include/ DESTINATION include PATTERN "*.in" EXCLUDE)
endfunction()

# vehicles/version.h, generated into the build tree and installed with the headers.
configure_file(core/include/vehicles/version.h.in
  ${PROJECT_BINARY_DIR}/generated/include/vehicles/version.h @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/generated/include/vehicles/version.h DESTINATION include/vehicles)

add_subdirectory(core)
add_subdirectory(behaviors)
add_subdirectory(arbiters)
add_subdirectory(builtins)
add_subdirectory(sim)
add_subdirectory(experiment)
add_subdirectory(viewer)
add_subdirectory(cli)

if(VEHICLES_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VEHICLES_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(VEHICLES_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# find_package(vehicles) for users' own behaviours.
include(CMakePackageConfigHelpers)
install(EXPORT vehiclesTargets NAMESPACE vehicles:: DESTINATION lib/cmake/vehicles)
configure_package_config_file(cmake/vehiclesConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/vehiclesConfig.cmake INSTALL_DESTINATION lib/cmake/vehicles)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vehiclesConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vehiclesConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/vehiclesConfigVersion.cmake DESTINATION lib/cmake/vehicles)
