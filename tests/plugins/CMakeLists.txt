# The test plug-in (its types in probe_types.cpp, compiled once; its entry point in
# probe_entry.cpp), its refused variants, and the checks of loading them through the `vehicles`
# command (check_plugins.py).
add_library(probe_types OBJECT probe_types.cpp)
target_link_libraries(probe_types PRIVATE vehicles::plugin_api vehicles_warnings)
set_target_properties(probe_types PROPERTIES POSITION_INDEPENDENT_CODE ON)
set(variants
    probe ""
    probe_v2 "PROBE_VERSION=\"0.4.0\""
    probe_abi99 "PROBE_ABI=99"
    probe_other_build "PROBE_BUILD_ID=\"vehicles 0.0.1, gcc 4.8\""
    probe_not_a_plugin "PROBE_NOT_A_PLUGIN"
    probe_taken "PROBE_TAKEN_NAME"
    probe_throws "PROBE_THROWS"
    probe_empty "PROBE_EMPTY"
    probe_reserved "PROBE_RESERVED")
set(targets)
while(variants)
  list(POP_FRONT variants name definition)
  vehicles_add_plugin(${name} probe_entry.cpp $<TARGET_OBJECTS:probe_types>)
  # (the same warnings and sanitizer flags as the framework: a sanitizer build's plug-ins are
  # sanitizer-built too)
  target_link_libraries(${name} PRIVATE vehicles_warnings)
  if(definition)
    target_compile_definitions(${name} PRIVATE ${definition})
  endif()
  list(APPEND targets ${name})
endwhile()
# A sanitizer-built plug-in, for the plain build to refuse (the sanitizer build loads its own).
if(NOT VEHICLES_SANITIZE)
  vehicles_add_plugin(probe_sanitized probe_entry.cpp probe_types.cpp)
  target_compile_options(probe_sanitized PRIVATE -fsanitize=address,undefined)
  target_link_options(probe_sanitized PRIVATE -fsanitize=address,undefined)
  list(APPEND targets probe_sanitized)
endif()
add_custom_target(test_plugins ALL DEPENDS ${targets})

add_test(NAME "plugins: load and refuse"
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_plugins.py
                 --vehicles $<TARGET_FILE:vehicles_cli> --plugins $<TARGET_FILE_DIR:probe>
                 --source ${PROJECT_SOURCE_DIR})
set_tests_properties("plugins: load and refuse" PROPERTIES LABELS plugins TIMEOUT 300)
