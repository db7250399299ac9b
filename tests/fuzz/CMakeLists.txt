# libFuzzer harnesses, one per reader (docs/RELIABILITY.md). Built only with EIGENGRASP_FUZZ (clang, ASan,
# UBSan). Each is also a ctest test that runs it for EIGENGRASP_FUZZ_SECONDS on its seed corpus (CI's
# smoke run); scripts/fuzz.sh runs them for longer.
set(EIGENGRASP_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzz.* test runs its harness")
set(EIGENGRASP_FUZZ_HARNESSES
    mesh_obj mesh_stl mesh_ply cloud_pcd cloud_ply image_png image_jpeg
    yaml_hand yaml_arm yaml_camera yaml_registry yaml_reach_scene yaml_run_scene yaml_eval
    json_intent json_grasps csv_posture
    CACHE INTERNAL "")
foreach(h ${EIGENGRASP_FUZZ_HARNESSES})
  add_executable(fuzz_${h} fuzz_${h}.cpp)
  target_link_libraries(fuzz_${h} PRIVATE eigengrasp_cli)
  target_include_directories(fuzz_${h} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/pipelines)
  target_compile_definitions(fuzz_${h} PRIVATE EIGENGRASP_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${h} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  # New inputs go to a corpus in the build tree; the seeds in tests/fuzz/corpus are only read. The smoke
  # runs start from the seeds alone (a fresh work corpus each time: their time stays bounded however
  # often CI runs in a kept tree); scripts/fuzz.sh keeps growing build-sanitize/fuzz/corpus.
  add_test(NAME fuzz.${h}
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 FUZZ_FRESH=1
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_harness.sh $<TARGET_FILE:fuzz_${h}> ${CMAKE_BINARY_DIR}/fuzz/smoke/${h}
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h} ${EIGENGRASP_FUZZ_SECONDS})
  set_tests_properties(fuzz.${h} PROPERTIES TIMEOUT 600 LABELS fuzz)
endforeach()
