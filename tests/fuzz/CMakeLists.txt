# Fuzz targets (see fuzz_documents.cpp and fuzz_cli.cpp). With VEHICLES_FUZZ (the asan preset,
# clang) they are libFuzzer executables, fuzzed for a fixed time by run_fuzz.py; otherwise they
# are linked with replay_main.cpp, a plain driver. Either way every input that once crashed or
# hung (regressions/<target>/) is replayed, in the source folder where the fuzzing runs (see
# fuzz_cli.cpp). A target without regressions has had no finding: its test comes with the first.
set(fuzz_libs_documents vehicles::experiment vehicles::builtins)
set(fuzz_libs_cli vehicles_cli_commands)

foreach(target documents cli)
  file(GLOB regressions CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}/*)
  if(VEHICLES_FUZZ)
    set(fuzzer fuzz_${target})
    add_executable(${fuzzer} fuzz_${target}.cpp)
    # libFuzzer's main and its instrumentation, for these executables only.
    target_compile_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
    target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
    # (given files rather than a folder, libFuzzer runs each once instead of fuzzing)
    set(replay ${fuzzer} -timeout=10 -rss_limit_mb=2048 ${regressions})
    # About 30 s of fuzzing each (the test command's budget is about a minute for both).
    add_test(NAME "fuzz: ${target}"
             COMMAND ${VEHICLES_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.py
                     --fuzzer $<TARGET_FILE:${fuzzer}> --target ${target}
                     --source ${PROJECT_SOURCE_DIR}
                     --scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch_${target}
                     --dump-malformed $<TARGET_FILE:dump_malformed>
                     --vehicles $<TARGET_FILE:vehicles_cli> --seconds 30)
    set_tests_properties("fuzz: ${target}" PROPERTIES LABELS fuzz TIMEOUT 180)
  else()
    set(fuzzer fuzz_${target}_replay)
    add_executable(${fuzzer} fuzz_${target}.cpp replay_main.cpp)
    set(replay ${fuzzer} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
  endif()
  target_link_libraries(${fuzzer} PRIVATE ${fuzz_libs_${target}} vehicles_warnings)
  target_compile_definitions(${fuzzer} PRIVATE VEHICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(regressions)
    add_test(NAME "fuzz regressions: ${target}" COMMAND ${replay}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties("fuzz regressions: ${target}" PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
endforeach()
