#!/usr/bin/env python3
"""What a Python call of plan adds over C++ (issue 15's target: <= 1 ms).

The same planner call (human20 on the mug, one chain, targets a1 and x at sigma 0.5, a fixed step
limit, so the same work and the same grasps) timed from C++ (bench/plan_call) and through the module
(eigengrasp.Planner.plan, with the grasps read back into numpy), interleaved in rounds so that the
machine's drift falls on both. Prints the medians and their difference per step limit, and, robust to
the machine's speed varying from call to call, the median time of a call outside the planner's own
clock (PlanResult.seconds) in each language: what the binding adds is the difference of those.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py build/bench/plan_call
"""
import statistics
import subprocess
import sys
import time

import eigengrasp as eg

cpp = sys.argv[1] if len(sys.argv) > 1 else "build/bench/plan_call"
hand, mug = eg.load_hand("human20"), eg.load_mesh("mug")
planner = eg.Planner(hand, mug, threads=1, chains=1, seed=1, max_grasps=10)
targets = {"a1": (0.5, 0.5), "x": (0.0, 0.5)}
for steps in (50, 500, 2000):
    reps = 200 if steps <= 500 else 60
    cpp_med, py_med, cpp_out, py_out = [], [], [], []
    for _ in range(3):  # rounds, interleaved
        line = subprocess.run([cpp, str(steps), str(reps)], capture_output=True, text=True, check=True).stdout
        cpp_med.append(float(line.split("median_us=")[1].split()[0]))
        cpp_out.append(float(line.split("outside_us=")[1].split()[0]))
        ts, outside = [], []
        for _ in range(reps):
            t0 = time.perf_counter()
            r = planner.plan(targets, budget=60.0, max_steps=steps)
            _ = [g.T_object_palm for g in r.grasps]  # the answer as numpy, as a user reads it
            ts.append((time.perf_counter() - t0) * 1e6)
            outside.append(ts[-1] - 1e6 * r.seconds)
        py_med.append(statistics.median(ts))
        py_out.append(statistics.median(outside))
    c, p = statistics.median(cpp_med), statistics.median(py_med)
    print(f"steps {steps:5d}: C++ median {c:9.1f} us, Python median {p:9.1f} us, Python adds {p - c:7.1f} us "
          f"(rounds C++ {[round(x) for x in cpp_med]}, Python {[round(x) for x in py_med]}), {len(r.grasps)} grasps; "
          f"outside the planner's clock: C++ {statistics.median(cpp_out):.1f} us, Python {statistics.median(py_out):.1f} us, "
          f"the binding adds {statistics.median(py_out) - statistics.median(cpp_out):.1f} us")
