find_package(Catch2 2 REQUIRED)
include(Catch)

# One Catch2 main, compiled once and shared by every test executable.
add_library(vehicles_test_main STATIC main.cpp)
target_link_libraries(vehicles_test_main PUBLIC Catch2::Catch2)
# No JSON_DIAGNOSTICS here: it changes nlohmann's ABI, so tests and libraries would disagree on
# the json type; the project's own ConfigError carries the JSON pointer instead.
target_compile_definitions(vehicles_test_main PUBLIC VEHICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# vehicles_test(NAME SOURCES... LIBS ...): a test executable whose cases ctest runs one by one.
function(vehicles_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE vehicles_test_main ${T_LIBS} vehicles_warnings)
  catch_discover_tests(${name} TEST_PREFIX "${name}: " PROPERTIES LABELS ${name})
endfunction()

vehicles_test(test_core
  SOURCES core/test_random.cpp core/test_registry.cpp core/test_controller.cpp
          core/test_conditions.cpp core/test_malformed.cpp core/test_files.cpp
          core/test_params.cpp
  LIBS vehicles::builtins)
vehicles_test(test_behaviors SOURCES behaviors/test_behaviors.cpp LIBS vehicles::behaviors)
vehicles_test(test_arbiters
  SOURCES arbiters/test_arbiters.cpp arbiters/test_state_machine.cpp
  LIBS vehicles::builtins)

file(GLOB sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
# (with the benchmark's limit, bench/limit*.cpp, which test_limit.cpp checks against the library)
set(limit_sources ${PROJECT_SOURCE_DIR}/bench/limit.cpp ${PROJECT_SOURCE_DIR}/bench/limit_setup.cpp
                  ${PROJECT_SOURCE_DIR}/bench/limit_collisions.cpp)
vehicles_test(test_sim SOURCES ${sim_tests} ${limit_sources} LIBS vehicles::sim vehicles::builtins)

file(GLOB experiment_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/experiment/*.cpp)
vehicles_test(test_experiment SOURCES ${experiment_tests} LIBS vehicles::experiment vehicles::builtins)

vehicles_test(test_viewer SOURCES viewer/test_replay.cpp LIBS vehicles::viewer vehicles::builtins)

# Prints the malformed configs of test_core as JSON, for the schema check below.
add_executable(dump_malformed core/dump_malformed.cpp)
target_link_libraries(dump_malformed PRIVATE nlohmann_json::nlohmann_json vehicles_warnings)

add_subdirectory(cli)
add_subdirectory(plugins)
add_subdirectory(mistakes)
add_subdirectory(fuzz)
# The replay page in a real browser: once, in the release build (the page does not depend on the
# sanitizers; the ASan build checks `vehicles view` itself through tests/cli).
# Sweeps on a real scheduler (Slurm, GNU parallel): once too, in the release build. The installed
# and the Debian package likewise (tests/package/).
if(NOT VEHICLES_SANITIZE)
  add_subdirectory(browser)
  add_subdirectory(cluster)
  add_subdirectory(package)
  add_subdirectory(plugin_example)
  add_subdirectory(python_example)
endif()

# The project's sources are clang-formatted (.clang-format: Google base, 100 columns).
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  file(GLOB_RECURSE formatted CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/core/*.h ${PROJECT_SOURCE_DIR}/core/*.cpp
    ${PROJECT_SOURCE_DIR}/behaviors/*.h ${PROJECT_SOURCE_DIR}/behaviors/*.cpp
    ${PROJECT_SOURCE_DIR}/arbiters/*.h ${PROJECT_SOURCE_DIR}/arbiters/*.cpp
    ${PROJECT_SOURCE_DIR}/sim/*.h ${PROJECT_SOURCE_DIR}/sim/*.cpp
    ${PROJECT_SOURCE_DIR}/experiment/*.h ${PROJECT_SOURCE_DIR}/experiment/*.cpp
    ${PROJECT_SOURCE_DIR}/cli/*.h ${PROJECT_SOURCE_DIR}/cli/*.cpp
    ${PROJECT_SOURCE_DIR}/viewer/*.h ${PROJECT_SOURCE_DIR}/viewer/*.cpp
    ${PROJECT_SOURCE_DIR}/python/*.h ${PROJECT_SOURCE_DIR}/python/*.cpp
    ${PROJECT_SOURCE_DIR}/examples/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.h
    ${PROJECT_SOURCE_DIR}/tests/*.cpp)
  add_test(NAME "format: clang-format" COMMAND ${CLANG_FORMAT} --dry-run -Werror ${formatted})
  set_tests_properties("format: clang-format" PROPERTIES LABELS format)
endif()
