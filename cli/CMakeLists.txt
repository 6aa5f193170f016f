# The commands and the command line (app.cpp) in a library, so that the option-parsing fuzzer
# (tests/fuzz/) links the same parser as the `vehicles` executable, which adds only main().
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(vehicles_cli_commands STATIC ${cli_sources})
target_include_directories(vehicles_cli_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vehicles_cli_commands
  PUBLIC vehicles::experiment vehicles::viewer vehicles::builtins CLI11::CLI11 fmt::fmt
  PRIVATE vehicles_warnings vehicles_fuzz_coverage)
# `vehicles --data-dir` (data_dir.cpp): the installed data relative to the executable's folder
# (bin/ -> share/vehicles), else the source tree of this build.
file(RELATIVE_PATH data_from_bin /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_DATADIR}/vehicles)
set_source_files_properties(data_dir.cpp PROPERTIES COMPILE_DEFINITIONS
  "VEHICLES_DATA_FROM_BIN=\"${data_from_bin}\";VEHICLES_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")

add_executable(vehicles_cli main.cpp)
set_target_properties(vehicles_cli PROPERTIES OUTPUT_NAME vehicles)
target_link_libraries(vehicles_cli PRIVATE vehicles_cli_commands vehicles_warnings)
install(TARGETS vehicles_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
