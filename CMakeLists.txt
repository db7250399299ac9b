cmake_minimum_required(VERSION 3.25)
project(eigengrasp VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Eigengrasp planning with operator targets and confidence")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(EIGENGRASP_BUILD_TESTS "Build the tests" ON)
option(EIGENGRASP_BUILD_BENCH "Build the benchmarks" ON)
# Instrumented builds (scripts/sanitize.sh, docs/RELIABILITY.md): everything with AddressSanitizer and
# UndefinedBehaviorSanitizer, and with EIGENGRASP_FUZZ (clang) the libFuzzer harnesses in tests/fuzz.
option(EIGENGRASP_SANITIZE "Build with ASan and UBSan" OFF)
option(EIGENGRASP_FUZZ "Build the libFuzzer harnesses (clang; implies EIGENGRASP_SANITIZE)" OFF)
if(EIGENGRASP_FUZZ)
  set(EIGENGRASP_SANITIZE ON)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EIGENGRASP_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
  endif()
endif()
if(EIGENGRASP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
  # Debian's OMPL and PCL free what Eigen allocates with plain free(): keep Eigen on malloc under ASan
  # (build notes, pitfall 18), or every OMPL solve reports a false mismatch.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  if(EIGENGRASP_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# PCL (later modules) appends its Find modules to CMAKE_MODULE_PATH: always ask for CONFIG packages.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED CONFIG)
find_package(assimp REQUIRED CONFIG)
find_package(urdfdom REQUIRED CONFIG)
find_package(mujoco REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(spdlog REQUIRED CONFIG)
find_package(Qhull REQUIRED CONFIG)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(meshoptimizer REQUIRED CONFIG)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)  # imgcodecs: tests and the dev tools only
find_package(apriltag REQUIRED)
find_package(fcl REQUIRED CONFIG)
find_package(ompl REQUIRED)   # OMPL 1.5 exports variables only (OMPL_INCLUDE_DIRS, OMPL_LIBRARIES), no target
find_library(TINYXML_LIBRARY tinyxml REQUIRED)   # the SRDF (urdfdom reads URDF with it too)
# PCL last: its config searches VTK and OpenNI (not needed, slow, and they add Qt flags to every PCL TU)
# and appends its own Find modules to CMAKE_MODULE_PATH (build-notes pitfalls 7 and 8).
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
set(CMAKE_DISABLE_FIND_PACKAGE_OpenNI ON)
set(CMAKE_DISABLE_FIND_PACKAGE_OpenNI2 ON)
# (io: the tests compare our PCD reader with PCL's; the library reads PCD and PLY itself.)
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters segmentation search kdtree features registration sample_consensus)

# Warnings as errors for the project's own code only.
add_library(eigengrasp_warnings INTERFACE)
# GCC 12 reports false -Wrestrict on std::string concatenation at -O3 (GCC PR 105329).
target_compile_options(eigengrasp_warnings INTERFACE -Wall -Wextra $<$<NOT:$<BOOL:${EIGENGRASP_SANITIZE}>>:-Werror> $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

# Strict YAML reading shared by the modules' readers (core/internal: header-only, never installed).
add_library(eigengrasp_yaml INTERFACE)
target_include_directories(eigengrasp_yaml INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/internal>)
target_link_libraries(eigengrasp_yaml INTERFACE yaml-cpp)

# Where the CLI and tests find the shipped datasets when run from the build tree.
set(EIGENGRASP_SOURCE_DATASETS "${CMAKE_CURRENT_SOURCE_DIR}/datasets")
set(EIGENGRASP_INSTALL_DATASETS "${CMAKE_INSTALL_FULL_DATADIR}/eigengrasp/datasets")

function(eigengrasp_module name)
  # eigengrasp_module(<name> SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(eigengrasp_${name} ${M_SOURCES})
  add_library(eigengrasp::${name} ALIAS eigengrasp_${name})
  target_include_directories(eigengrasp_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(eigengrasp_${name} PUBLIC ${M_PUBLIC_DEPS}
                        PRIVATE ${M_PRIVATE_DEPS} $<BUILD_INTERFACE:eigengrasp_warnings>)
  set_target_properties(eigengrasp_${name} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS eigengrasp_${name} EXPORT eigengraspTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${name}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

eigengrasp_module(core
  SOURCES core/src/error.cpp core/src/transform.cpp core/src/mesh.cpp core/src/mesh_io.cpp
          core/src/primitives.cpp core/src/scene.cpp core/src/kinematic_tree.cpp
          core/src/urdf_loader.cpp core/src/mjcf_loader.cpp core/src/renderer.cpp
          core/src/data_paths.cpp core/src/gltf.cpp core/src/mesh_simplify.cpp core/src/image_io.cpp core/src/ply.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS embree assimp::assimp urdfdom::urdfdom_model mujoco::mujoco PNG::PNG JPEG::JPEG meshoptimizer::meshoptimizer ${TINYXML_LIBRARY})
target_compile_definitions(eigengrasp_core PRIVATE
  EIGENGRASP_SOURCE_DATASETS="${EIGENGRASP_SOURCE_DATASETS}"
  EIGENGRASP_INSTALL_DATASETS="${EIGENGRASP_INSTALL_DATASETS}")

eigengrasp_module(hand
  SOURCES hand/src/eigengrasp_subspace.cpp hand/src/pca.cpp hand/src/hand_model.cpp
          hand/src/hand_state.cpp hand/src/auto_grasp.cpp hand/src/posture_csv.cpp hand/src/self_collision.cpp
  PUBLIC_DEPS eigengrasp_core
  PRIVATE_DEPS yaml-cpp $<BUILD_INTERFACE:eigengrasp_yaml>)

eigengrasp_module(planning
  SOURCES planning/src/annealing.cpp planning/src/termination.cpp planning/src/grasp_wrench_space.cpp
          planning/src/search_space.cpp planning/src/energy.cpp planning/src/simulated_annealing.cpp
          planning/src/grasp_chain.cpp planning/src/grasp_planner.cpp planning/src/online_planner.cpp
  PUBLIC_DEPS eigengrasp_hand
  PRIVATE_DEPS Qhull::qhull_r)

# The umbrella target: everything a user of the library needs.
eigengrasp_module(perception
  SOURCES perception/src/camera.cpp perception/src/apriltag.cpp perception/src/objects.cpp perception/src/annotate.cpp
          perception/src/point_cloud.cpp perception/src/registration.cpp perception/src/cloud_image.cpp
          perception/src/cloud_io.cpp
  PUBLIC_DEPS eigengrasp_core
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_calib3d apriltag::apriltag yaml-cpp $<BUILD_INTERFACE:eigengrasp_yaml> Qhull::qhull_r
               pcl_common pcl_filters pcl_segmentation pcl_search pcl_kdtree pcl_features pcl_registration
               pcl_sample_consensus)
# The two PCL translation units: GCC 12 gives false -Warray-bounds/-Wstringop-overflow inside PCL's and
# Eigen's templates (build notes, pitfall 9); warnings stay on, not as errors there.
set_source_files_properties(perception/src/point_cloud.cpp perception/src/registration.cpp PROPERTIES
  COMPILE_OPTIONS "-Wno-error;-Wno-array-bounds;-Wno-stringop-overflow")

eigengrasp_module(reach
  SOURCES reach/src/arm_model.cpp reach/src/ik.cpp reach/src/collision_world.cpp reach/src/reach_planner.cpp
  PUBLIC_DEPS eigengrasp_hand
  PRIVATE_DEPS fcl yaml-cpp $<BUILD_INTERFACE:eigengrasp_yaml> ${TINYXML_LIBRARY} ${OMPL_LIBRARIES})
target_include_directories(eigengrasp_reach SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})

add_library(eigengrasp_eigengrasp INTERFACE)
add_library(eigengrasp::eigengrasp ALIAS eigengrasp_eigengrasp)
target_link_libraries(eigengrasp_eigengrasp INTERFACE eigengrasp_core eigengrasp_hand eigengrasp_planning eigengrasp_perception eigengrasp_reach)
set_target_properties(eigengrasp_eigengrasp PROPERTIES EXPORT_NAME eigengrasp)
install(TARGETS eigengrasp_eigengrasp EXPORT eigengraspTargets)

# The command-line tool: CLI11 is expensive to compile, so it lives in one TU (cli_main.cpp).
# The CLI's jobs as a library of their own (not installed), so the tests can call them; the executable is
# argument parsing only (CLI11 is slow to compile: one translation unit).
add_library(eigengrasp_cli STATIC pipelines/hand_commands.cpp pipelines/plan_command.cpp pipelines/cli_support.cpp
            pipelines/intent_stream.cpp pipelines/online_command.cpp pipelines/experiment_command.cpp pipelines/operator_model.cpp
            pipelines/localize_command.cpp pipelines/localize_cloud_command.cpp pipelines/reach_command.cpp
            pipelines/reach_scene.cpp pipelines/run_scene.cpp pipelines/run_command.cpp pipelines/eval_dataset.cpp pipelines/eval_command.cpp)
target_include_directories(eigengrasp_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/pipelines)
target_link_libraries(eigengrasp_cli PUBLIC eigengrasp::eigengrasp nlohmann_json::nlohmann_json PRIVATE eigengrasp_yaml eigengrasp_warnings)
add_executable(eigengrasp pipelines/cli_main.cpp)
target_link_libraries(eigengrasp PRIVATE eigengrasp_cli CLI11::CLI11 eigengrasp_warnings)
install(TARGETS eigengrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY datasets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/eigengrasp/datasets)

# Package config so find_package(eigengrasp) works from another project.
install(EXPORT eigengraspTargets NAMESPACE eigengrasp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eigengrasp)
configure_package_config_file(cmake/eigengraspConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/eigengraspConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eigengrasp)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/eigengraspConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/eigengraspConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/eigengraspConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eigengrasp)

if(EIGENGRASP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EIGENGRASP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Developer tool (not installed): regenerates datasets/scenes/tabletop from ../shared/data's tag bitmaps.
add_executable(make_tabletop_scene pipelines/dev/make_tabletop_scene.cpp)
target_link_libraries(make_tabletop_scene PRIVATE eigengrasp::eigengrasp opencv_core opencv_imgproc opencv_imgcodecs eigengrasp_warnings)
set_target_properties(make_tabletop_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/pipelines)
