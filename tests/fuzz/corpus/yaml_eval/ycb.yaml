# An eigengrasp eval dataset (docs/FORMATS.md): the planner over objects × hands × σ × seeds.
objects: [mug, soup_can]            # names under datasets/objects, or mesh paths relative to this file
# ycb: ../../../shared/data/ycb-elpis/ycb   # optional: every <dir>/<name>/google_16k/textured.obj as well
hands: [human20, barrett]
sigmas: [none, 0.5, 0.9]            # operator confidence on a reference grasp's variables (none: no target)
budget: 1.0                          # s per trial (the planner stops at its first form-closure grasp)
seeds: 10
report_budgets: [0.005, 0.01, 0.03, 0.1, 0.3, 1.0]   # s: the success-against-budget curve
