cmake_minimum_required(VERSION 3.25)
project(vehicles VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Behaviour-based control of Braitenberg-style robots with pluggable arbiters")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Install locations (bin, include, lib or Debian's multiarch lib/<triplet> under /usr, share).
include(GNUInstallDirs)

option(VEHICLES_WERROR "Treat warnings in the project's own code as errors" ON)
option(VEHICLES_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VEHICLES_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(VEHICLES_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(VEHICLES_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
option(VEHICLES_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, with VEHICLES_SANITIZE)" OFF)

# The Python module (python/): built when pybind11 and Debian's Python 3 (its headers) are found,
# except in the sanitizer build (an ASan runtime must be the first library of the process, which
# python3 is not built with). Its extension links the framework's static libraries into a shared
# object, so these are then compiled as position-independent code (see vehicles_module).
set(vehicles_python_default OFF)
if(NOT VEHICLES_SANITIZE)
  # (Python3 first: pybind11 then uses it rather than its own search, which takes the first
  # python3 on PATH)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python of the Python module")
  find_package(Python3 QUIET COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(pybind11_FOUND AND Python3_FOUND)
    set(vehicles_python_default ON)
  else()
    message(STATUS "vehicles: the Python module is skipped (needs pybind11-dev and python3-dev)")
  endif()
endif()
option(VEHICLES_BUILD_PYTHON "Build the Python module (python/; needs pybind11)"
       ${vehicles_python_default})
if(VEHICLES_BUILD_PYTHON AND VEHICLES_SANITIZE)
  message(FATAL_ERROR "VEHICLES_BUILD_PYTHON: not with VEHICLES_SANITIZE (python3 has no ASan)")
elseif(VEHICLES_BUILD_PYTHON AND NOT (pybind11_FOUND AND Python3_FOUND))
  message(FATAL_ERROR "VEHICLES_BUILD_PYTHON needs pybind11-dev and python3-dev "
                      "(${Python3_EXECUTABLE})")
endif()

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
# (The same sanitizer options go to the installed vehicles::vehicles and vehicles::plugin_api, so
# that what is built against a sanitizer build links and loads.)
set(vehicles_sanitizer_compile_options "")
set(vehicles_sanitizer_link_options "")
if(VEHICLES_SANITIZE)
  set(vehicles_sanitizer_compile_options -fsanitize=address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  set(vehicles_sanitizer_link_options -fsanitize=address,undefined)
  # -O1: the sanitizers' usual level; it builds in about half the time of -O2 and still runs
  # the tests quickly.
  target_compile_options(vehicles_warnings INTERFACE -O1 ${vehicles_sanitizer_compile_options})
  target_link_options(vehicles_warnings INTERFACE ${vehicles_sanitizer_link_options})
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
# (Modules and the only links between them). Each module is recorded (the global property
# VEHICLES_MODULES, its include folder in VEHICLES_MODULE_INCLUDE_DIRS) for the package's
# vehicles::vehicles and vehicles::plugin_api below.
function(vehicles_module name)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(vehicles_${name} STATIC ${sources})
  add_library(vehicles::${name} ALIAS vehicles_${name})
  set_target_properties(vehicles_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME vehicles_${name})
  target_include_directories(vehicles_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(vehicles_${name} PUBLIC ${ARGN}
                        PRIVATE $<BUILD_INTERFACE:vehicles_warnings> $<BUILD_INTERFACE:vehicles_fuzz_coverage>)
  if(VEHICLES_BUILD_PYTHON)
    # (for the Python extension, a shared object; no semantic interposition, so that calls
    # between the framework's own functions are direct and inlined as in a -fPIE build)
    set_target_properties(vehicles_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(vehicles_${name} PRIVATE -fno-semantic-interposition)
  endif()
  install(TARGETS vehicles_${name} EXPORT vehiclesTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN "*.in" EXCLUDE)
  set_property(GLOBAL APPEND PROPERTY VEHICLES_MODULES vehicles_${name})
  set_property(GLOBAL APPEND PROPERTY VEHICLES_MODULE_INCLUDE_DIRS
               ${CMAKE_CURRENT_SOURCE_DIR}/include)
endfunction()

# vehicles/version.h, generated into the build tree and installed with the headers.
configure_file(core/include/vehicles/version.h.in
  ${PROJECT_BINARY_DIR}/generated/include/vehicles/version.h @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/generated/include/vehicles/version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vehicles)

add_subdirectory(core)
add_subdirectory(behaviors)
add_subdirectory(arbiters)
add_subdirectory(builtins)
add_subdirectory(sim)
add_subdirectory(experiment)
add_subdirectory(viewer)
add_subdirectory(plugins)
add_subdirectory(cli)

# The package's two targets, after every module (including plugins/, when it exists):
# vehicles::vehicles links every module, for programs and unit tests; vehicles::plugin_api has
# the headers of every module and of the header-only libraries they use, and no framework
# library: a plug-in uses the framework's code of the `vehicles` command that loads it
# (cmake/vehiclesPlugin.cmake).
get_property(vehicles_modules GLOBAL PROPERTY VEHICLES_MODULES)
get_property(vehicles_module_includes GLOBAL PROPERTY VEHICLES_MODULE_INCLUDE_DIRS)
if(TARGET vehicles_plugins AND NOT vehicles_plugins IN_LIST vehicles_modules)
  list(APPEND vehicles_modules vehicles_plugins)
endif()
add_library(vehicles_all INTERFACE)
add_library(vehicles::vehicles ALIAS vehicles_all)
set_target_properties(vehicles_all PROPERTIES EXPORT_NAME vehicles)
target_link_libraries(vehicles_all INTERFACE ${vehicles_modules})
target_compile_features(vehicles_all INTERFACE cxx_std_20)
target_compile_options(vehicles_all INTERFACE ${vehicles_sanitizer_compile_options})
target_link_options(vehicles_all INTERFACE ${vehicles_sanitizer_link_options})

add_library(vehicles_plugin_api INTERFACE)
add_library(vehicles::plugin_api ALIAS vehicles_plugin_api)
set_target_properties(vehicles_plugin_api PROPERTIES EXPORT_NAME plugin_api)
foreach(dir ${vehicles_module_includes} ${PROJECT_BINARY_DIR}/generated/include)
  target_include_directories(vehicles_plugin_api INTERFACE $<BUILD_INTERFACE:${dir}>)
endforeach()
target_include_directories(vehicles_plugin_api INTERFACE
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# (fmt is a shared library: the plug-in and the command use the same one)
target_link_libraries(vehicles_plugin_api INTERFACE nlohmann_json::nlohmann_json Eigen3::Eigen
                      fmt::fmt)
target_compile_features(vehicles_plugin_api INTERFACE cxx_std_20)
target_compile_options(vehicles_plugin_api INTERFACE ${vehicles_sanitizer_compile_options})
target_link_options(vehicles_plugin_api INTERFACE ${vehicles_sanitizer_link_options})
install(TARGETS vehicles_all vehicles_plugin_api EXPORT vehiclesTargets)
include(cmake/vehiclesPlugin.cmake)

# The shipped data, found at run time by `vehicles --data-dir` (cli/data_dir.cpp): the robot
# models, vehicles, scenarios and experiments, the schema they name ("$schema":
# "../../schema/vehicles.schema.json") and the examples' sources, for reading.
set(VEHICLES_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/vehicles)
install(DIRECTORY configs/ DESTINATION ${VEHICLES_INSTALL_DATADIR}/configs)
install(FILES schema/vehicles.schema.json DESTINATION ${VEHICLES_INSTALL_DATADIR}/schema)
install(DIRECTORY examples/ DESTINATION ${VEHICLES_INSTALL_DATADIR}/examples
  PATTERN "build" EXCLUDE)

if(VEHICLES_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# (after enable_testing: its pytest suite is a test)
if(VEHICLES_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(VEHICLES_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(VEHICLES_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# find_package(vehicles) for users' own behaviours and plug-ins (docs/extending.md).
include(CMakePackageConfigHelpers)
set(VEHICLES_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/vehicles)
install(EXPORT vehiclesTargets NAMESPACE vehicles:: DESTINATION ${VEHICLES_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/vehiclesConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/vehiclesConfig.cmake
  INSTALL_DESTINATION ${VEHICLES_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vehiclesConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vehiclesConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/vehiclesConfigVersion.cmake cmake/vehiclesPlugin.cmake
  DESTINATION ${VEHICLES_INSTALL_CMAKEDIR})

# The Debian package: `cpack -G DEB` in the build folder (docs/extending.md). One package holds
# the command, the libraries, the headers, the CMake package and the data, under /usr. Depends:
# the shared libraries the command needs to run, written out (what dpkg-shlibdeps says of a
# Debian 12 build; written here so that making the package needs no dpkg-dev). Recommends: what
# find_package(vehicles) finds through find_dependency, i.e. what an outside project needs to
# build against it; apt installs them by default, and the command runs without them.
if(PROJECT_IS_TOP_LEVEL)
  set(CPACK_GENERATOR DEB)
  set(CPACK_PACKAGE_NAME vehicles)
  set(CPACK_PACKAGE_VENDOR "the vehicles authors")
  set(VEHICLES_PACKAGE_MAINTAINER
      "vehicles maintainers <maintainers@users.noreply.vehicles.example>"
      CACHE STRING "The Debian package's Maintainer field")
  set(CPACK_PACKAGE_CONTACT "${VEHICLES_PACKAGE_MAINTAINER}")
  set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
  set(CPACK_PACKAGE_DESCRIPTION "The vehicles command (validate, run, sweep, compare, view, \
analyze), the C++ framework's static libraries and headers with its CMake package \
(find_package(vehicles), vehicles_add_plugin), robot models, example configs and the JSON \
Schema of the documents.")
  set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  set(CPACK_DEBIAN_PACKAGE_SECTION science)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "libc6 (>= 2.35), libfmt9 (>= 9.1.0+ds1), libgcc-s1 (>= 3.4), libstdc++6 (>= 12)")
  set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "cmake (>= 3.25), g++, libeigen3-dev (>= 3.3), \
nlohmann-json3-dev (>= 3.10), libfmt-dev, libboost-dev (>= 1.74)")
  if(VEHICLES_BUILD_PYTHON)
    # (the Python module, for the python3 it was built for; pandas for its sweeps' tables)
    math(EXPR next_minor "${Python3_VERSION_MINOR} + 1")
    string(APPEND CPACK_DEBIAN_PACKAGE_RECOMMENDS ", python3 (>= ${Python3_VERSION_MAJOR}."
           "${Python3_VERSION_MINOR}), python3 (<< ${Python3_VERSION_MAJOR}.${next_minor}), "
           "python3-numpy, python3-pandas")
  endif()
  include(CPack)
endif()
