# The table of realistic mistakes (cases/*/case.json): each case's command, and the file, JSON
# pointer (or option), expected, found and suggestion of its error; every faulty document also
# judged by the JSON Schema. Debian's python3 with python3-jsonschema (scripts/bootstrap).
set(VEHICLES_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with the jsonschema module")
add_test(NAME "mistakes: table"
         COMMAND ${VEHICLES_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_mistakes.py
                 --vehicles $<TARGET_FILE:vehicles_cli> --source ${PROJECT_SOURCE_DIR})
set_tests_properties("mistakes: table" PROPERTIES LABELS cli)
