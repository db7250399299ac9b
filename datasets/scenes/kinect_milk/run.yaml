# An eigengrasp run scene from a real Kinect frame (PCL's test data): the milk carton among other objects
# on a table. The milk model is registered to its cluster (FPFH, RANSAC, ICP); the other clusters become
# convex hulls (obstacles); the table is a box under the segmented plane. The camera pose is chosen so
# that the table top is the arm's z = 0 plane and the milk stands 0.5 m in front of the arm (the frame
# was not taken with a robot). World = the arm's base frame; metres and radians.
cloud: scan.pcd
models: models
unknown_as_hull: true
T_world_camera: {translation: [-0.214922, -0.060623, 0.464291], quaternion_wxyz: [-0.326624701, 0.628946864, -0.623982501, 0.329223306]}
arm: panda
hand: human20
target: {name: milk}
# Planning ends 0.02 s after the first grasp the arm can approach (settle), so the run answers in under
# half a second; that grasp is then most often the one executed, so it must have ε ≥ 0.01 (a grasp just
# inside closure holds only with a large squeeze). Over seeds 1–16, a settle of 0.02 s and of 0.05 s kept
# the same grasps and executed the same one (3 seeds found a second grasp); 0.01 s lost one of those.
# The approach cone is the default 75°.
plan: {budget: 1.0, max_grasps: 5, seed: 1, settle: 0.02, min_epsilon: 0.01}
reach: {count: 1, planner: RRTConnect, plan_time: 1.0, rounds: 3}
