# A project outside the tree that uses an installed eigengrasp through find_package: every component
# (no COMPONENTS) and the umbrella target; it calls the pipeline (runScene).
cmake_minimum_required(VERSION 3.25)
project(eigengrasp_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(eigengrasp 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE eigengrasp::eigengrasp)
