# End-to-end checks of the `vehicles` command and of the JSON Schema it prints. They use
# Debian's python3 with python3-jsonschema (installed by scripts/bootstrap).
set(VEHICLES_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with the jsonschema module")
set(check ${VEHICLES_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.py
    --vehicles $<TARGET_FILE:vehicles_cli> --source ${PROJECT_SOURCE_DIR}
    --malformed $<TARGET_FILE:dump_malformed>)
foreach(name validate_configs validate_errors list decide decide_errors run_options run_profile
        misspelt validate_robot level_errors warnings integers help_examples outputs_distinct
        outputs_special inputs_special
        schema_valid schema_keys schema_accepts_configs schema_rejects_malformed schema_committed reference docs_links readme_claims
        sweep sweep_killed)
  add_test(NAME "cli: ${name}" COMMAND ${check} ${name})
  set_tests_properties("cli: ${name}" PROPERTIES LABELS cli)
endforeach()

# Out of memory: the check limits the address space, which the sanitizers' shadow memory
# cannot live with, so it runs in the release build only.
if(NOT VEHICLES_SANITIZE)
  add_test(NAME "cli: out_of_memory" COMMAND ${check} out_of_memory)
  set_tests_properties("cli: out_of_memory" PROPERTIES LABELS cli)
endif()

# `vehicles analyze` and `vehicles plot` end to end (standard library only).
set(check_stats ${VEHICLES_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_stats.py
    --vehicles $<TARGET_FILE:vehicles_cli> --source ${PROJECT_SOURCE_DIR})
foreach(name analyze_json analyze_degenerate_json analyze_errors analyze_spec plot)
  add_test(NAME "cli: ${name}" COMMAND ${check_stats} ${name})
  set_tests_properties("cli: ${name}" PROPERTIES LABELS cli)
endforeach()

# `vehicles view` and `vehicles snapshot` end to end (what they write; the page's drawing is
# checked in a real browser by tests/browser/).
set(check_viewer ${VEHICLES_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_viewer.py
    --vehicles $<TARGET_FILE:vehicles_cli> --source ${PROJECT_SOURCE_DIR})
foreach(name view_page view_trace view_run view_side_by_side snapshot view_errors progress)
  add_test(NAME "cli: ${name}" COMMAND ${check_viewer} ${name})
  set_tests_properties("cli: ${name}" PROPERTIES LABELS cli)
endforeach()
