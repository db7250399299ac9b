# Every shipped hand over the YCB set in ../shared/data (the table in docs/PERFORMANCE.md, issue 7):
# build/eigengrasp eval --dataset datasets/eval/ycb_all_hands.yaml --out /tmp/ev_ycb   (about 5 minutes)
ycb: ../../../shared/data/ycb-elpis/ycb
hands: [human20, monkey20, shadow, barrett, panda_gripper, allegro, robotiq_2f85]
sigmas: [none, 0.5, 0.9]
budget: 1.0
seeds: 5
report_budgets: [0.005, 0.01, 0.03, 0.1, 0.3, 1.0]
# The paper's planner (the hand files' frictions on the mesh), as its figures in docs/PERFORMANCE.md
# were measured; eval plans for physics unless a dataset says otherwise.
plan_for: geometry
