# Planner and reach over the YCB set (docs/FORMATS.md, eval dataset): each object stands on a table
# 0.5 m in front of the Panda, human20 on its flange; a trial's grasp must pass the approach test while
# planning and is then reached (OMPL RRTConnect). Behind the reach table in docs/PERFORMANCE.md.
ycb: ../../../shared/data/ycb-elpis/ycb
hands: [human20]
sigmas: [none]
budget: 1.0
seeds: 3
reach: {arm: panda, place: [0.5, 0.0, 0.0], planner: RRTConnect, plan_time: 1.0}
# The paper's planner (the hand files' frictions on the mesh), as its figures in docs/PERFORMANCE.md
# were measured; eval plans for physics unless a dataset says otherwise.
plan_for: geometry
