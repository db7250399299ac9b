# Only the planning component: it must configure with the perception and reach dependencies (PCL,
# OpenCV, OMPL, apriltag, fcl) and core's private ones (Embree, Assimp, MuJoCo, ...) unavailable.
cmake_minimum_required(VERSION 3.25)
project(eigengrasp_consumer_planning LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
foreach(p PCL OpenCV ompl apriltag fcl embree assimp mujoco urdfdom Qhull yaml-cpp meshoptimizer PNG JPEG)
  set(CMAKE_DISABLE_FIND_PACKAGE_${p} ON)
endforeach()
find_package(eigengrasp 0.1 REQUIRED COMPONENTS planning)
if(TARGET eigengrasp::perception OR TARGET eigengrasp::reach OR TARGET eigengrasp::pipelines)
  message(FATAL_ERROR "COMPONENTS planning loaded more than planning and what it uses")
endif()
add_executable(consumer_planning main.cpp)
target_link_libraries(consumer_planning PRIVATE eigengrasp::planning)
