# The commands and the command line (app.cpp) in a library, so that the option-parsing fuzzer
# (tests/fuzz/) links the same parser as the `vehicles` executable, which adds only main().
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(vehicles_cli_commands STATIC ${cli_sources})
target_include_directories(vehicles_cli_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vehicles_cli_commands
  PUBLIC vehicles::experiment vehicles::viewer vehicles::builtins vehicles::plugins CLI11::CLI11 fmt::fmt
  PRIVATE vehicles_warnings vehicles_fuzz_coverage)
# `vehicles --data-dir` (data_dir.cpp): the installed data relative to the executable's folder
# (bin/ -> share/vehicles), else the source tree of this build.
file(RELATIVE_PATH data_from_bin /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_DATADIR}/vehicles)
set_source_files_properties(data_dir.cpp PROPERTIES COMPILE_DEFINITIONS
  "VEHICLES_DATA_FROM_BIN=\"${data_from_bin}\";VEHICLES_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")

add_executable(vehicles_cli main.cpp)
set_target_properties(vehicles_cli PROPERTIES OUTPUT_NAME vehicles)
target_link_libraries(vehicles_cli PRIVATE vehicles_cli_commands vehicles::plugins vehicles_warnings)
# Plug-ins (vehicles/plugin.h) link none of the framework's libraries: they use its code from this
# executable, which therefore holds every object of every module (whole archives, also those the
# command itself never references) and exports their symbols.
set_target_properties(vehicles_cli PROPERTIES ENABLE_EXPORTS ON)
set(whole_modules)
foreach(m core behaviors arbiters builtins sim experiment viewer plugins)
  list(APPEND whole_modules $<TARGET_FILE:vehicles_${m}>)
endforeach()
# ($<LINK_LIBRARY:WHOLE_ARCHIVE,...> refuses a library also linked without the feature, as these
# are through vehicles_cli_commands; hence the plain linker flags.)
target_link_options(vehicles_cli PRIVATE -Wl,--whole-archive ${whole_modules} -Wl,--no-whole-archive)
install(TARGETS vehicles_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
