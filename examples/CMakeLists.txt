# Numbered tutorials; each is built and run by the tests, its output compared with expected/.
foreach(example 01_fear 02_custom_behavior 03_compare_arbiters)
  add_executable(example_${example} ${example}.cpp)
  # (01 and 02 need no simulator: a controller on percepts built by hand)
  target_link_libraries(example_${example} PRIVATE vehicles::builtins vehicles_warnings)
  if(example STREQUAL "03_compare_arbiters")
    target_link_libraries(example_${example} PRIVATE vehicles::sim)
  endif()
  target_compile_definitions(example_${example} PRIVATE VEHICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(VEHICLES_BUILD_TESTS)
    add_test(NAME "example: ${example}"
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:example_${example}>
                     -DEXPECTED=${CMAKE_CURRENT_SOURCE_DIR}/expected/${example}.txt
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
    set_tests_properties("example: ${example}" PROPERTIES LABELS examples)
  endif()
endforeach()
