# The installed package and the Debian package (check_package.py), made from this build folder
# once it is built: `cmake --install` builds nothing, and `cpack` first runs the build's
# preinstall step, which then finds everything up to date. Not in the sanitizer build: what they
# check does not depend on the sanitizers, and a package is made from a release build.
set(VEHICLES_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with the jsonschema module")
set(check_package ${VEHICLES_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_package.py
    --build ${PROJECT_BINARY_DIR} --source ${PROJECT_SOURCE_DIR}
    --vehicles $<TARGET_FILE:vehicles_cli> --version ${PROJECT_VERSION}
    --cmake ${CMAKE_COMMAND} --cpack ${CMAKE_CPACK_COMMAND} --cxx ${CMAKE_CXX_COMPILER}
    --generator "${CMAKE_GENERATOR}")
foreach(name install outside_project deb)
  add_test(NAME "package: ${name}" COMMAND ${check_package} ${name})
  set_tests_properties("package: ${name}" PROPERTIES LABELS package TIMEOUT 900)
endforeach()
