# The Python module `vehicles` (docs/python.md): the extension _vehicles (pybind11) and the pure
# Python package around it. In the build tree the package is build/.../python/vehicles/, so that
# PYTHONPATH=<build>/python imports it; `cmake --install` puts it where Debian's python3 looks
# for packages under the prefix (/usr/lib/python3/dist-packages for the .deb).
pybind11_add_module(_vehicles MODULE NO_EXTRAS src/module.cpp src/convert.cpp src/py_behavior.cpp
                    src/sweep.cpp
                    src/world_replay.cpp src/world_edits.cpp)
target_link_libraries(_vehicles PRIVATE vehicles::experiment vehicles::viewer vehicles::builtins
                      vehicles_warnings)
target_include_directories(_vehicles PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(_vehicles PRIVATE VEHICLES_PYTHON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/vehicles)
set_target_properties(_vehicles PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
# The pure-Python files beside the extension, copied again whenever they change.
set(python_files __init__.py)
foreach(f ${python_files})
  configure_file(vehicles/${f} ${package_dir}/${f} COPYONLY)
endforeach()

# (lib/python3/dist-packages, not under CMAKE_INSTALL_LIBDIR: with the prefix /usr that is
# Debian's lib/<triplet>, where python3 does not look)
set(VEHICLES_INSTALL_PYTHONDIR lib/python3/dist-packages CACHE STRING
    "Where the Python package vehicles/ is installed, relative to the prefix")
install(TARGETS _vehicles LIBRARY DESTINATION ${VEHICLES_INSTALL_PYTHONDIR}/vehicles)
list(TRANSFORM python_files PREPEND vehicles/)
install(FILES ${python_files} DESTINATION ${VEHICLES_INSTALL_PYTHONDIR}/vehicles)

# The pytest suite, in the release build only (VEHICLES_BUILD_PYTHON is off in the sanitizer
# build: python3 is not built with ASan, whose runtime must come first in the process).
if(VEHICLES_BUILD_TESTS)
  add_test(NAME "python: pytest"
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties("python: pytest" PROPERTIES LABELS python TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};VEHICLES_SOURCE_DIR=${PROJECT_SOURCE_DIR};VEHICLES_COMMAND=$<TARGET_FILE:vehicles_cli>")
endif()
