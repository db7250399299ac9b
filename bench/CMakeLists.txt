find_package(benchmark REQUIRED)
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE eigengrasp::eigengrasp benchmark::benchmark eigengrasp_warnings)
target_compile_definitions(bench_core PRIVATE EIGENGRASP_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")

add_executable(bench_planning bench_planning.cpp)
target_link_libraries(bench_planning PRIVATE eigengrasp::eigengrasp benchmark::benchmark eigengrasp_warnings)
target_compile_definitions(bench_planning PRIVATE EIGENGRASP_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")

# A pipeline benchmark, not Google Benchmark: distributions of the time to the first grasp.
add_executable(first_grasp first_grasp.cpp)
target_link_libraries(first_grasp PRIVATE eigengrasp::eigengrasp eigengrasp_warnings)
target_compile_definitions(first_grasp PRIVATE EIGENGRASP_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets"
                           EIGENGRASP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# Intent-to-answer latency of the on-line planner.
add_executable(online_latency online_latency.cpp)
target_link_libraries(online_latency PRIVATE eigengrasp::eigengrasp eigengrasp_warnings)
target_compile_definitions(online_latency PRIVATE EIGENGRASP_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")

add_executable(bench_perception bench_perception.cpp)
target_link_libraries(bench_perception PRIVATE eigengrasp::eigengrasp benchmark::benchmark eigengrasp_warnings)
target_compile_definitions(bench_perception PRIVATE EIGENGRASP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# Segmentation precision and recall on the labelled mOSD scenes (the table in docs/PERFORMANCE.md).
add_executable(mosd_segmentation mosd_segmentation.cpp)
target_link_libraries(mosd_segmentation PRIVATE eigengrasp::eigengrasp eigengrasp_warnings)
target_compile_definitions(mosd_segmentation PRIVATE EIGENGRASP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# IK and reach time distributions, and reach success on reachable goals (docs/PERFORMANCE.md).
add_executable(reach_stats reach_stats.cpp)
target_link_libraries(reach_stats PRIVATE eigengrasp::eigengrasp eigengrasp_warnings)

# End-to-end run times on the bundled scenes (docs/PERFORMANCE.md).
add_executable(run_stats run_stats.cpp)
target_link_libraries(run_stats PRIVATE eigengrasp_cli eigengrasp_warnings)
target_compile_definitions(run_stats PRIVATE EIGENGRASP_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")
