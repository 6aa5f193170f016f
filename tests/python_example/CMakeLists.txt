# The Python tour (examples/python/tour.py) run as a user would, from the source tree with the
# build's module on PYTHONPATH: it must exit 0 and write its figures. With the module only
# (VEHICLES_BUILD_PYTHON; never in the sanitizer build), which is configured after tests/, so
# the guard is the option and the module's folder a generator expression. Skipped (77) when
# python3-matplotlib is not installed.
if(VEHICLES_BUILD_PYTHON)
  add_test(NAME "python: tour"
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_tour.py
            --source ${PROJECT_SOURCE_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/tour)
  set_tests_properties("python: tour" PROPERTIES LABELS python TIMEOUT 300
    SKIP_RETURN_CODE 77
    ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:_vehicles>/..")
endif()
