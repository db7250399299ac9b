find_package(benchmark REQUIRED)

# eigengrasp_bench(<name> [LIBS ...]): bench/<name>.cpp against the libraries, with the shipped datasets
# and ../shared/data where the benchmark reads them.
function(eigengrasp_bench name)
  cmake_parse_arguments(B "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${B_LIBS} eigengrasp_warnings)
  target_compile_definitions(${name} PRIVATE EIGENGRASP_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets"
                             EIGENGRASP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
endfunction()

# Google Benchmark: FK, queries, collision, auto-grasp; annealing steps, energies, ε; AprilTag,
# segmentation, registration.
eigengrasp_bench(bench_core LIBS eigengrasp::eigengrasp benchmark::benchmark)
eigengrasp_bench(bench_planning LIBS eigengrasp::eigengrasp benchmark::benchmark)
eigengrasp_bench(bench_perception LIBS eigengrasp::eigengrasp benchmark::benchmark)

# Pipeline benchmarks (distributions, not Google Benchmark), each behind a table in docs/PERFORMANCE.md:
eigengrasp_bench(first_grasp LIBS eigengrasp::eigengrasp)         # the time to the first form-closure grasp
eigengrasp_bench(online_latency LIBS eigengrasp::eigengrasp)      # intent-to-answer latency of the on-line planner
eigengrasp_bench(mosd_segmentation LIBS eigengrasp::eigengrasp)   # segmentation precision and recall on mOSD
eigengrasp_bench(single_view LIBS eigengrasp::eigengrasp)         # single-view YCB localisation against the truth (issue 18)
eigengrasp_bench(reach_stats LIBS eigengrasp::eigengrasp)         # IK, collision checks, reach and its success
eigengrasp_bench(run_stats LIBS eigengrasp_cli)                   # eigengrasp run's stage times on the bundled scenes
eigengrasp_bench(plan_call LIBS eigengrasp::planning)            # one plan call from C++, beside bench/python_overhead.py
target_compile_definitions(run_stats PRIVATE EIGENGRASP_CLI="$<TARGET_FILE:eigengrasp>")
add_dependencies(run_stats eigengrasp)
eigengrasp_bench(steering LIBS eigengrasp::eigengrasp)            # does the operator steer: distances to the intent against σ
eigengrasp_bench(live_loop LIBS eigengrasp_cli)  # online --replay of an operator's reach at 30–200 Hz
target_compile_definitions(live_loop PRIVATE EIGENGRASP_CLI="$<TARGET_FILE:eigengrasp>")
add_dependencies(live_loop eigengrasp)
eigengrasp_bench(sim_bench LIBS eigengrasp::simulation)            # held in simulation, its cost, verified grasps/s, the decompositions
