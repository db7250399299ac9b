# Every shipped hand over the YCB set, each trial's first form-closure grasp tested in MuJoCo on
# DexGraspBench's force protocol (docs/SIMULATION.md; the held-rate table in docs/PERFORMANCE.md):
# build/eigengrasp eval --dataset datasets/eval/ycb_sim.yaml --out /tmp/ev_sim
ycb: ../../../shared/data/ycb-elpis/ycb
hands: [human20, monkey20, shadow, barrett, panda_gripper]
sigmas: [none]
budget: 1.0
seeds: 5
report_budgets: [0.01, 0.03, 0.1, 0.3, 1.0]
simulate: force
# Planned for physics (the default, said here: docs/PERFORMANCE.md, "Planning for physics"): every contact
# closes with the simulation's μ = 0.6 (not the hand files' rubber μ = 1); ε ≥ 0.05 (a grasp just inside
# closure resists the 1 N push only with a crushing squeeze; not for the parallel jaws, whose two pads
# have a small ε on any long object); on the shape the simulation tests (the convex decomposition: a
# finger 1 mm from the mesh can be inside a hull that bridges a concavity).
plan_for: physics
