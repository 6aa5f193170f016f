# The sweep on a real scheduler: examples/cluster/ run end to end and compared byte for byte
# with a one-machine sweep. "slurm" starts munged, slurmctld and slurmd on localhost (root;
# Debian's slurm-wlm and munge), "parallel" uses GNU parallel (Debian's parallel). Neither
# skips: a missing package or a daemon that cannot start fails the test with the reason and
# the daemons' logs. RUN_SERIAL: the Slurm node is given all of the machine's CPUs, both checks
# run sweeps on both cores, and the daemons take loopback ports that must stay free until they
# bind them.
set(VEHICLES_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with the jsonschema module")
foreach(name slurm parallel)
  add_test(NAME "cluster: ${name}"
    COMMAND ${VEHICLES_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_cluster.py ${name}
            --vehicles $<TARGET_FILE:vehicles_cli> --source ${PROJECT_SOURCE_DIR}
            --work ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set_tests_properties("cluster: ${name}" PROPERTIES LABELS cluster TIMEOUT 600 RUN_SERIAL TRUE)
endforeach()
