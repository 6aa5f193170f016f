# The outside example (examples/plugin/) end to end against this build's installed package: the
# build stage installs the build folder into a temporary prefix, builds the example there with
# find_package(vehicles) and runs its unit tests; the commands stage uses the installed
# `vehicles --plugin libcurious.so` for list, schema, validate, run, sweep and compare. The
# example is built with this build's compiler: the command refuses a plug-in built by another.
# RUN_SERIAL: the example's build takes both cores.
set(plugin_example_work ${CMAKE_CURRENT_BINARY_DIR}/work)
set(plugin_example_args --build ${PROJECT_BINARY_DIR} --source ${PROJECT_SOURCE_DIR}
    --work ${plugin_example_work} --cmake ${CMAKE_COMMAND} --ctest ${CMAKE_CTEST_COMMAND}
    --cxx ${CMAKE_CXX_COMPILER} --generator "${CMAKE_GENERATOR}")
add_test(NAME "plugin example: install, build and unit-test"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_plugin_example.py build
          ${plugin_example_args})
add_test(NAME "plugin example: list, schema, validate, run, sweep, compare"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_plugin_example.py commands
          ${plugin_example_args})
set_tests_properties("plugin example: install, build and unit-test" PROPERTIES
  LABELS plugin_example TIMEOUT 1200 RUN_SERIAL TRUE FIXTURES_SETUP plugin_example)
set_tests_properties("plugin example: list, schema, validate, run, sweep, compare" PROPERTIES
  LABELS plugin_example TIMEOUT 600 FIXTURES_REQUIRED plugin_example)
