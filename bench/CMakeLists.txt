find_package(benchmark REQUIRED)
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE eigengrasp::eigengrasp benchmark::benchmark eigengrasp_warnings)
target_compile_definitions(bench_core PRIVATE EIGENGRASP_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")

add_executable(bench_planning bench_planning.cpp)
target_link_libraries(bench_planning PRIVATE eigengrasp::eigengrasp benchmark::benchmark eigengrasp_warnings)
target_compile_definitions(bench_planning PRIVATE EIGENGRASP_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")
