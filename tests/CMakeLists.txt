find_package(GTest REQUIRED)
include(GoogleTest)

# Third-party data that is not in the repository (../shared/data beside the clone). Tests that need it skip
# with one line when it is missing; $EIGENGRASP_SHARED_DATA overrides the folder, at configure time for the
# CLI tests and at run time for the C++ tests.
if(DEFINED ENV{EIGENGRASP_SHARED_DATA})
  set(eigengrasp_shared_default "$ENV{EIGENGRASP_SHARED_DATA}")
else()
  set(eigengrasp_shared_default "${PROJECT_SOURCE_DIR}/../shared/data")
endif()
set(EIGENGRASP_SHARED_DATA "${eigengrasp_shared_default}" CACHE PATH "Third-party data used by tests")

function(eigengrasp_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main eigengrasp_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    EIGENGRASP_SHARED_DATA="${EIGENGRASP_SHARED_DATA}"
    EIGENGRASP_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets"
    EIGENGRASP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  # Decompositions are cached in the build tree, not in the user's ~/.cache.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 300 LABELS ${name} ENVIRONMENT "EIGENGRASP_CACHE=${CMAKE_BINARY_DIR}/test_cache")
endfunction()

eigengrasp_test(test_core
  SOURCES core/test_mesh.cpp core/test_mesh_io.cpp core/test_scene.cpp core/test_kinematics.cpp
          core/test_robot_description.cpp core/test_renderer.cpp core/test_gltf.cpp
  LIBS eigengrasp::core nlohmann_json::nlohmann_json mujoco::mujoco)

eigengrasp_test(test_hand
  SOURCES hand/test_eigengrasp_subspace.cpp hand/test_hand_model.cpp hand/test_auto_grasp.cpp hand/test_self_collision.cpp
  LIBS eigengrasp::hand)

# Under ASan and UBSan (scripts/sanitize.sh) the module tests of core, hand, planning and reach run, and
# the cloud reader's; the point-cloud segmentation and registration (PCL, prebuilt without
# instrumentation, most of the suite's time) and the CLI tests do not: their readers are fuzzed instead.
if(NOT EIGENGRASP_SANITIZE)
eigengrasp_test(test_perception
  SOURCES perception/test_apriltag.cpp perception/test_point_cloud.cpp perception/test_verify.cpp perception/test_symmetry.cpp
  LIBS eigengrasp::perception opencv_imgproc opencv_imgcodecs)
# (test_point_cloud renders with the core Scene; eigengrasp::perception brings core.)

endif()

eigengrasp_test(test_cloud_io SOURCES perception/test_cloud_io.cpp LIBS eigengrasp::perception pcl_io pcl_common)
target_compile_options(test_cloud_io PRIVATE -Wno-error $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds -Wno-stringop-overflow>)

# Our normals and FPFH against PCL's features library (which the product no longer links).
eigengrasp_test(test_features SOURCES perception/test_features.cpp LIBS eigengrasp::perception pcl_features pcl_search pcl_kdtree pcl_common)
target_compile_options(test_features PRIVATE -Wno-error $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds -Wno-stringop-overflow>)

eigengrasp_test(test_grid_search SOURCES perception/test_grid_search.cpp LIBS pcl_search pcl_kdtree pcl_common)
# PCL's headers: no -Werror there (build notes, pitfall 9).
target_compile_options(test_grid_search PRIVATE -Wno-error $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds -Wno-stringop-overflow>)

eigengrasp_test(test_reach SOURCES reach/test_reach.cpp LIBS eigengrasp::reach)

eigengrasp_test(test_simulation SOURCES simulation/test_simulation.cpp LIBS eigengrasp::simulation mujoco::mujoco)

if(NOT EIGENGRASP_SANITIZE)
eigengrasp_test(test_pipelines SOURCES pipelines/test_intent_stream.cpp pipelines/test_reach_cli.cpp pipelines/test_run_cli.cpp pipelines/test_eval_cli.cpp
                               pipelines/test_pipelines_api.cpp pipelines/test_simulate_cli.cpp pipelines/test_hand_new.cpp pipelines/test_dexgraspbench.cpp LIBS eigengrasp_cli yaml-cpp)
target_compile_definitions(test_pipelines PRIVATE EIGENGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_pipelines PRIVATE ${PROJECT_SOURCE_DIR}/pipelines)

add_subdirectory(pipelines)
endif()

# find_package(eigengrasp) from another project, against an install of this build (not of an instrumented
# one: the consumer would need the same sanitizer flags).
if(NOT EIGENGRASP_SANITIZE)
  add_test(NAME package.find_package
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/find_package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} $<$<BOOL:${EIGENGRASP_HAVE_PYTHON}>:${Python_EXECUTABLE}>)
  set_tests_properties(package.find_package PROPERTIES TIMEOUT 600)
endif()

eigengrasp_test(test_planning
  SOURCES planning/test_annealing.cpp planning/test_grasp_wrench_space.cpp planning/test_planner.cpp
          planning/test_online.cpp planning/test_squeeze.cpp
  LIBS eigengrasp::planning)

# The on-line planner's threads under ThreadSanitizer: the planning sources are compiled again with the
# instrumentation (core and hand, which hold no threads of their own, are linked as built).
option(EIGENGRASP_TSAN_TEST "Build the ThreadSanitizer test of the on-line planner" ON)
if(EIGENGRASP_SANITIZE)  # TSan cannot share a build with ASan
  set(EIGENGRASP_TSAN_TEST OFF)
endif()
if(EIGENGRASP_TSAN_TEST)
  get_target_property(eigengrasp_planning_sources eigengrasp_planning_objects SOURCES)
  list(TRANSFORM eigengrasp_planning_sources PREPEND "${PROJECT_SOURCE_DIR}/")
  add_executable(test_online_tsan planning/test_online.cpp planning/test_planner.cpp ${eigengrasp_planning_sources})
  target_include_directories(test_online_tsan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/planning/include
                             ${PROJECT_SOURCE_DIR}/planning/src)
  target_compile_options(test_online_tsan PRIVATE -fsanitize=thread -O1 -g)
  target_link_options(test_online_tsan PRIVATE -fsanitize=thread)
  target_link_libraries(test_online_tsan PRIVATE eigengrasp::hand Qhull::qhull_r GTest::gtest_main eigengrasp_warnings)
  target_compile_definitions(test_online_tsan PRIVATE EIGENGRASP_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets"
                             EIGENGRASP_SHARED_DATA="${EIGENGRASP_SHARED_DATA}" EIGENGRASP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  add_test(NAME OnlinePlanner.tsan_concurrent_stream
           COMMAND test_online_tsan --gtest_filter=OnlinePlanner.a_concurrent_stream_of_intents_keeps_answers_in_order:OnlinePlanner.answers_an_intent_with_grasps_tagged_by_it:OnlinePlanner.every_intent_of_a_fast_stream_ends_with_exactly_one_last_event:GraspPlanner.the_same_seed_gives_the_same_grasps_on_any_thread_count:GraspPlanner.an_exception_in_a_chain_reaches_the_caller_after_every_chain_stopped)
  set_tests_properties(OnlinePlanner.tsan_concurrent_stream PROPERTIES TIMEOUT 300
                       ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1 second_deadlock_stack=1")
endif()

# The Python module's tests (pytest, Debian's python3-pytest), against the build tree's module.
if(EIGENGRASP_HAVE_PYTHON)
  add_test(NAME python.pytest COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 600 ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;EIGENGRASP_DATASETS=${PROJECT_SOURCE_DIR}/datasets;EIGENGRASP_CACHE=${PROJECT_BINARY_DIR}/test_cache")
endif()

if(EIGENGRASP_FUZZ)
  add_subdirectory(fuzz)
endif()
