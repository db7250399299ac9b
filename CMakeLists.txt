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

# Every module is built once (an object library) and linked both ways: a shared library, installed and
# exported as eigengrasp::<name> (a consumer needs only the dependencies of the components it asks for),
# and a static one for the command-line tool, the tests and the benchmarks (the CLI keeps loading only
# the system's libraries; docs/PERFORMANCE.md). In the build tree eigengrasp::<name> is the static one.
set(EIGENGRASP_COMPONENTS "" CACHE INTERNAL "")
function(eigengrasp_module name)
  # eigengrasp_module(<name> SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ... [COMPONENT_DEPS ...] [FIND_DEPS ...])
  # COMPONENT_DEPS: the eigengrasp modules it uses publicly; FIND_DEPS: the find_dependency() lines a
  # consumer of the shared library needs (its public third-party dependencies).
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS;COMPONENT_DEPS;FIND_DEPS" ${ARGN})
  set(obj eigengrasp_${name}_objects)
  add_library(${obj} OBJECT ${M_SOURCES})
  target_include_directories(${obj} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>)
  set(static_deps "")
  foreach(d ${M_COMPONENT_DEPS})
    list(APPEND static_deps eigengrasp_${d}_static)
  endforeach()
  target_link_libraries(${obj} PUBLIC ${static_deps} ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS} eigengrasp_warnings)

  add_library(eigengrasp_${name}_static STATIC $<TARGET_OBJECTS:${obj}>)
  target_include_directories(eigengrasp_${name}_static PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>)
  target_link_libraries(eigengrasp_${name}_static PUBLIC ${static_deps} ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  add_library(eigengrasp::${name} ALIAS eigengrasp_${name}_static)

  set(shared_deps "")
  foreach(d ${M_COMPONENT_DEPS})
    list(APPEND shared_deps eigengrasp_${d})
  endforeach()
  add_library(eigengrasp_${name} SHARED $<TARGET_OBJECTS:${obj}>)
  target_include_directories(eigengrasp_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(eigengrasp_${name} PUBLIC ${shared_deps} ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  set_target_properties(eigengrasp_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME eigengrasp_${name}
                        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
                        INSTALL_RPATH "$ORIGIN")
  install(TARGETS eigengrasp_${name} EXPORT eigengrasp_${name}_targets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT eigengrasp_${name}_targets NAMESPACE eigengrasp:: FILE eigengrasp_${name}Targets.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eigengrasp)
  install(DIRECTORY ${name}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # What the package config needs to know of the component.
  string(REPLACE ";" " " comp_deps "${M_COMPONENT_DEPS}")
  set(find "")
  foreach(f ${M_FIND_DEPS})
    string(APPEND find "    find_dependency(${f})\n")
  endforeach()
  set(EIGENGRASP_COMPONENT_BLOCKS "${EIGENGRASP_COMPONENT_BLOCKS}set(_eigengrasp_deps_${name} \"${comp_deps}\")\nmacro(_eigengrasp_find_${name})\n${find}endmacro()\n" PARENT_SCOPE)
  set(EIGENGRASP_COMPONENTS ${EIGENGRASP_COMPONENTS} ${name} CACHE INTERNAL "")
endfunction()

set(EIGENGRASP_COMPONENT_BLOCKS "")
set(EIGENGRASP_COMPONENTS "" CACHE INTERNAL "")
eigengrasp_module(core
  SOURCES core/src/error.cpp core/src/transform.cpp core/src/mesh.cpp core/src/mesh_io.cpp
          core/src/primitives.cpp core/src/scene.cpp core/src/kinematic_tree.cpp
          core/src/urdf_loader.cpp core/src/mjcf_loader.cpp core/src/renderer.cpp
          core/src/data_paths.cpp core/src/termination.cpp core/src/gltf.cpp core/src/mesh_simplify.cpp core/src/image_io.cpp core/src/ply.cpp core/src/convex_hull.cpp
  PUBLIC_DEPS Eigen3::Eigen
  FIND_DEPS "Eigen3 3.3 NO_MODULE"
  PRIVATE_DEPS embree assimp::assimp urdfdom::urdfdom_model mujoco::mujoco PNG::PNG JPEG::JPEG meshoptimizer::meshoptimizer Qhull::qhull_r ${TINYXML_LIBRARY})
target_compile_definitions(eigengrasp_core_objects PRIVATE
  EIGENGRASP_SOURCE_DATASETS="${EIGENGRASP_SOURCE_DATASETS}"
  EIGENGRASP_INSTALL_DATASETS="${EIGENGRASP_INSTALL_DATASETS}")

eigengrasp_module(hand
  SOURCES hand/src/eigengrasp_subspace.cpp hand/src/pca.cpp hand/src/hand_model.cpp
          hand/src/hand_state.cpp hand/src/auto_grasp.cpp hand/src/posture_csv.cpp hand/src/self_collision.cpp hand/src/hand_draft.cpp
  COMPONENT_DEPS core
  PRIVATE_DEPS yaml-cpp eigengrasp_yaml)

eigengrasp_module(planning
  SOURCES planning/src/annealing.cpp planning/src/grasp_wrench_space.cpp
          planning/src/search_space.cpp planning/src/energy.cpp planning/src/simulated_annealing.cpp
          planning/src/grasp_chain.cpp planning/src/grasp_planner.cpp planning/src/online_planner.cpp planning/src/squeeze.cpp
  COMPONENT_DEPS hand
  PRIVATE_DEPS Qhull::qhull_r)

eigengrasp_module(perception
  SOURCES perception/src/camera.cpp perception/src/apriltag.cpp perception/src/objects.cpp perception/src/annotate.cpp
          perception/src/point_cloud.cpp perception/src/registration.cpp perception/src/cloud_image.cpp
          perception/src/cloud_io.cpp perception/src/verify.cpp perception/src/symmetry.cpp
  COMPONENT_DEPS core
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_calib3d apriltag::apriltag yaml-cpp eigengrasp_yaml Qhull::qhull_r
               pcl_common pcl_search pcl_kdtree)
# (PCL's features, segmentation, sample-consensus and filters libraries are not linked: their symbol
# relocations cost each process ~100 ms at start. The normals, FPFH and plane RANSAC are our own;
# ICP is PCL's header templates.)
# The two PCL translation units: GCC 12 gives false -Warray-bounds/-Wstringop-overflow inside PCL's and
# Eigen's templates (build notes, pitfall 9); warnings stay on, not as errors there.
set_source_files_properties(perception/src/point_cloud.cpp perception/src/registration.cpp PROPERTIES
  COMPILE_OPTIONS "-Wno-error;-Wno-array-bounds;-Wno-stringop-overflow")

eigengrasp_module(reach
  SOURCES reach/src/arm_model.cpp reach/src/ik.cpp reach/src/collision_world.cpp reach/src/reach_planner.cpp reach/src/trajectory.cpp
  COMPONENT_DEPS hand
  PRIVATE_DEPS fcl yaml-cpp eigengrasp_yaml ${TINYXML_LIBRARY} ${OMPL_LIBRARIES})
target_include_directories(eigengrasp_reach_objects SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})


# Physics validation (MuJoCo): grasps tested on DexGraspBench's protocol, objects as convex decompositions.
eigengrasp_module(simulation
  SOURCES simulation/src/convex_decomposition.cpp simulation/src/grasp_simulation.cpp simulation/src/validate.cpp
  COMPONENT_DEPS planning
  PRIVATE_DEPS mujoco::mujoco)

# The pipeline as a library (run, eval, cloud localization, the experiments, grasps and trajectories in
# and out): installed, with the command-line tool a thin layer on top of it.
eigengrasp_module(pipelines
  SOURCES pipelines/src/support.cpp pipelines/src/reach_scene.cpp pipelines/src/reach_pictures.cpp pipelines/src/yaml_io.cpp pipelines/src/grasp_io.cpp pipelines/src/dexgraspbench.cpp pipelines/src/run_scene.cpp pipelines/src/run.cpp
          pipelines/src/localize_cloud.cpp pipelines/src/eval_dataset.cpp pipelines/src/eval.cpp pipelines/src/operator_model.cpp
          pipelines/src/experiment.cpp pipelines/src/targets.cpp pipelines/src/simulate.cpp pipelines/src/hand_new.cpp pipelines/src/plan_for.cpp
  COMPONENT_DEPS planning simulation perception reach
  PRIVATE_DEPS nlohmann_json::nlohmann_json yaml-cpp eigengrasp_yaml)

# The umbrella target: everything a user of the library needs.
add_library(eigengrasp_eigengrasp INTERFACE)
add_library(eigengrasp::eigengrasp ALIAS eigengrasp_eigengrasp)
target_link_libraries(eigengrasp_eigengrasp INTERFACE eigengrasp_core_static eigengrasp_hand_static eigengrasp_planning_static eigengrasp_simulation_static eigengrasp_perception_static
                      eigengrasp_reach_static eigengrasp_pipelines_static)

# The command-line tool: it parses, calls the library and writes. Its commands are a static library of
# their own (not installed) so the tests can call them; CLI11 is slow to compile, so it is one TU.
add_library(eigengrasp_cli STATIC cli/hand_commands.cpp cli/plan_command.cpp cli/cli_support.cpp cli/intent_stream.cpp cli/online_command.cpp
            cli/experiment_command.cpp cli/localize_command.cpp cli/localize_cloud_command.cpp cli/reach_command.cpp cli/run_command.cpp cli/eval_command.cpp cli/simulate_command.cpp)
target_include_directories(eigengrasp_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli ${CMAKE_CURRENT_SOURCE_DIR}/pipelines/src)
target_link_libraries(eigengrasp_cli PUBLIC eigengrasp_pipelines_static nlohmann_json::nlohmann_json PRIVATE eigengrasp_yaml eigengrasp_warnings)
add_executable(eigengrasp cli/cli_main.cpp)
target_link_libraries(eigengrasp PRIVATE eigengrasp_cli CLI11::CLI11 eigengrasp_warnings)
install(TARGETS eigengrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY datasets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/eigengrasp/datasets)

# Package config: find_package(eigengrasp [COMPONENTS core hand planning perception reach pipelines]) loads
# the components asked for (all without COMPONENTS), those they use, and only their public dependencies.
string(REPLACE ";" " " EIGENGRASP_ALL_COMPONENTS "${EIGENGRASP_COMPONENTS}")
configure_package_config_file(cmake/eigengraspConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/eigengraspConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eigengrasp)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/eigengraspConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/eigengraspConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/eigengraspConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eigengrasp)

# The Python module `eigengrasp` (pybind11; Debian's python3, where python3-numpy, -pytest and -distributed
# are): build/python/eigengrasp in the build tree, lib/python3/dist-packages/eigengrasp when installed. It
# links the static libraries, so it is one self-contained extension.
option(EIGENGRASP_BUILD_PYTHON "Build the Python module" ON)
if(EIGENGRASP_BUILD_PYTHON AND NOT EIGENGRASP_SANITIZE)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)  # not a pyenv's on PATH: Debian's packages are Debian's Python's
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG)
endif()
if(EIGENGRASP_BUILD_PYTHON AND pybind11_FOUND AND NOT EIGENGRASP_SANITIZE)
  pybind11_add_module(eigengrasp_python python/eigengrasp_module.cpp)
  target_link_libraries(eigengrasp_python PRIVATE eigengrasp_pipelines_static eigengrasp_warnings)
  set_target_properties(eigengrasp_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/eigengrasp)
  configure_file(python/eigengrasp/__init__.py ${CMAKE_BINARY_DIR}/python/eigengrasp/__init__.py COPYONLY)
  set(EIGENGRASP_PYTHON_DIR "lib/python3/dist-packages" CACHE STRING "Where the Python package is installed, under the prefix")
  install(TARGETS eigengrasp_python LIBRARY DESTINATION ${EIGENGRASP_PYTHON_DIR}/eigengrasp)
  install(FILES python/eigengrasp/__init__.py DESTINATION ${EIGENGRASP_PYTHON_DIR}/eigengrasp)
  set(EIGENGRASP_HAVE_PYTHON ON)
else()
  set(EIGENGRASP_HAVE_PYTHON OFF)
endif()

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
