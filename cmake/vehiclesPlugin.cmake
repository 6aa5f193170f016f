# vehicles_add_plugin(NAME SOURCES...): a plug-in of the `vehicles` command, lib<NAME>.so, loaded
# with `vehicles --plugin PATH` or a document's "plugins" list (docs/extending.md).
#
# It links vehicles::plugin_api: the framework's headers and the header-only libraries they use,
# and no framework library. The framework's code a plug-in calls is resolved from the program
# that loads it, so that the process holds one copy of it (one symbol table, one registry); that
# is also why the plug-in is not linked with -Wl,--no-undefined.
#
# Included by the project's own CMakeLists.txt (for the in-tree test plug-ins) and by the
# installed vehiclesConfig.cmake (for find_package(vehicles)).
include_guard(GLOBAL)

function(vehicles_add_plugin name)
  if(NOT ARGN)
    message(FATAL_ERROR "vehicles_add_plugin(${name}): no source files")
  endif()
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE vehicles::plugin_api)
  target_compile_features(${name} PRIVATE cxx_std_20)
  set_target_properties(${name} PROPERTIES PREFIX "lib" SUFFIX ".so")
endfunction()
