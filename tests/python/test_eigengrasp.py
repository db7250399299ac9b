"""The Python module: hands and meshes, planning with targets (numpy), the on-line planner's callback,
a scene run, eval in one process and on a Dask LocalCluster of 2 workers, grasps in and out."""
import json
import os
from pathlib import Path

import numpy as np
import pytest

import eigengrasp as eg

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def human():
    return eg.load_hand("human20")


@pytest.fixture(scope="module")
def mug():
    return eg.load_mesh("mug")


def test_hands_and_meshes_load_with_numpy_views(human, mug):
    assert human.name == "human20"
    assert human.eigengrasps == 2
    assert len(human.posture_joints) == human.open_posture.shape[0]
    assert mug.vertices.shape[1] == 3 and mug.faces.shape[1] == 3
    assert mug.faces.max() < mug.vertices.shape[0]
    with pytest.raises(FileNotFoundError, match="tentacle"):
        eg.load_hand("tentacle")


def test_targets_steer_the_plan_and_the_grasps_come_back_as_numpy(human, mug):
    planner = eg.Planner(human, mug, threads=1, chains=1, seed=3, max_grasps=1)
    assert planner.variables[:2] == ["a1", "a2"]
    free = planner.plan(budget=60.0, max_steps=30000)
    assert free.status == "found", free.reason
    g = free.grasps[0]
    assert g.T_object_palm.shape == (4, 4)
    assert np.allclose(g.T_object_palm[3], [0, 0, 0, 1])
    assert g.posture.shape == (len(human.posture_joints),)
    assert g.epsilon > 0
    # σ = 1 on the wrist's x: the grasp is planned there exactly (the target is the value itself).
    x = float(g.values[planner.variables.index("x")])
    pinned = planner.plan({"x": (x, 1.0)}, budget=60.0, max_steps=30000)
    assert pinned.grasps, pinned.reason
    assert abs(pinned.grasps[0].values[planner.variables.index("x")] - x) < 1e-12
    # The same seed and step limit: the same grasp (the call is deterministic through Python too).
    again = planner.plan(budget=60.0, max_steps=30000)
    assert np.array_equal(again.grasps[0].T_object_palm, g.T_object_palm)
    with pytest.raises(ValueError, match="budget"):
        planner.plan(budget=-1)


def test_an_approach_cone_bounds_the_searched_approach(human, mug):
    axis = np.array([1.0, 0.0, -1.0]) / np.sqrt(2.0)
    planner = eg.Planner(human, mug, threads=1, chains=2, seed=2, max_grasps=3, approach_cone=((1.0, 0.0, -1.0), 0.9))
    r = planner.plan(budget=60.0, max_steps=30000)
    assert r.grasps, r.reason
    th, ph = planner.variables.index("theta"), planner.variables.index("phi")
    for g in r.grasps:
        t, p = g.values[th], g.values[ph]
        d = np.array([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)])
        assert d @ axis >= np.cos(0.9) - 1e-9
    with pytest.raises(ValueError, match="approach cone"):
        eg.Planner(human, mug, approach_cone=((0.0, 0.0, 0.0), 0.9))


def test_a_recorded_posture_becomes_targets_on_the_amplitudes(human, tmp_path):
    joint = human.posture_joints[0]
    (tmp_path / "p.yaml").write_text(f"{joint}: 0.4\n")
    t = eg.posture_targets(human, str(tmp_path / "p.yaml"), 0.7)
    assert [v for v, _, _ in t] == ["a1", "a2"] and all(s == 0.7 for _, _, s in t)
    (tmp_path / "q.yaml").write_text("no_such_joint: 0.4\n")
    with pytest.raises(ValueError, match="no_such_joint"):
        eg.posture_targets(human, str(tmp_path / "q.yaml"), 0.7)


def test_grasps_are_written_and_read_back(human, mug, tmp_path):
    planner = eg.Planner(human, mug, threads=1, chains=1, seed=1, max_grasps=2)
    r = planner.plan(budget=60.0, max_steps=20000)
    planner.save(str(tmp_path / "g.json"), r, "mug")
    back = eg.load_grasps(str(tmp_path / "g.json"), human)
    assert len(back) == len(r.grasps)
    assert np.allclose(back[0]["T_object_palm"], r.grasps[0].T_object_palm, atol=1e-12)
    assert np.allclose(back[0]["posture"], r.grasps[0].posture)
    # The grasp's physics comes back with it: where the closing starts and the squeeze.
    assert np.allclose(back[0]["squeeze"], r.grasps[0].squeeze, atol=1e-9)
    assert np.allclose(back[0]["closing_start"], r.grasps[0].closing_start, atol=1e-9)
    (tmp_path / "bad.json").write_text('{"grasps": [{"T_object_palm": 3}]}')
    with pytest.raises(ValueError, match="bad.json"):
        eg.load_grasps(str(tmp_path / "bad.json"), human)


def test_the_online_planner_calls_back_with_grasps_for_the_intent(human, mug):
    events = []
    with eg.OnlinePlanner(human, mug, lambda e: events.append((e.type, e.intent, e.grasp.epsilon)), budget=30.0, max_grasps=2, threads=2) as online:
        online.submit(1, amplitudes=np.array([0.3, 0.0]), confidence=0.5)
        assert online.wait_idle(60.0)
    mine = [e for e in events if e[1] == 1]
    assert any(t == "grasp" for t, _, _ in mine), events
    assert mine[-1][0] in ("done", "gave_up")
    assert all(eps > 0 for t, _, eps in mine if t == "grasp")


def test_an_exception_in_the_callback_is_raised_in_python_not_lost(human, mug):
    def boom(e):
        raise RuntimeError("callback refused")
    online = eg.OnlinePlanner(human, mug, boom, budget=30.0, max_grasps=1)
    online.submit(1, confidence=0.0)
    with pytest.raises(RuntimeError, match="callback refused"):
        online.wait_idle(60.0)
    online.close()


def test_a_scene_runs_to_a_reached_grasp(tmp_path):
    r = eg.run_scene(str(ROOT / "datasets/scenes/tabletop/run.yaml"), out=str(tmp_path))
    assert r["outcome"] == "ok", r["reason"]
    assert [s["status"] for s in r["stages"]] == ["ok"] * 5
    assert (tmp_path / "trajectory.json").exists() and (tmp_path / "scene.gltf").exists()
    assert r["planned"][0]["seed"] == 1  # the scene's plan.seed; `seed` replaces it
    assert eg.run_scene(str(ROOT / "datasets/scenes/tabletop/run.yaml"), seed=3)["planned"][0]["seed"] == 3
    bad = eg.run_scene("/no/such/run.yaml")
    assert bad["outcome"] == "bad_input" and bad["exit_code"] == 2


def _dataset(tmp_path):
    d = tmp_path / "d.yaml"
    d.write_text("objects: [soup_can, mug]\nhands: [human20]\nsigmas: [none, 0.5]\nseeds: 2\nmax_steps: 2000\nbudget: 60\n")
    return d


def test_eval_in_process_and_one_trial_at_a_time_agree(tmp_path):
    d = _dataset(tmp_path)
    trials = eg.eval_trials(str(d))
    assert len(trials) == 8
    s = eg.run_eval(str(d), str(tmp_path / "whole"), workers=2, report=False)
    assert s["ran"] == 8
    whole = {r["trial"]: r for r in eg.read_trials(str(tmp_path / "whole/trials.csv"))}
    one = eg.run_trial(str(d), 3)
    ref = whole[one["trial"]]
    assert one["found"] == ref["found"] and one["steps"] == ref["steps"]
    assert np.allclose(one["T_object_palm"], ref["T_object_palm"], atol=1e-8)


def test_eval_on_a_dask_local_cluster_of_two_workers_equals_one_whole_run(tmp_path):
    distributed = pytest.importorskip("distributed")
    d = _dataset(tmp_path)
    eg.run_eval(str(d), str(tmp_path / "whole"), workers=1, report=False)
    env = {"PYTHONPATH": os.environ.get("PYTHONPATH", "")}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, env=env) as cluster, \
            distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        n = eg.eval_dask(str(d), str(tmp_path / "dask"), client, report=False)
        ran_on = client.run(lambda: os.getpid())
    assert n == 8
    assert len(set(ran_on.values())) == 2  # two worker processes
    strip = lambda rows: sorted((r["trial"], r["found"], r["steps"], round(r["epsilon"], 9)) for r in rows)
    assert strip(eg.read_trials(str(tmp_path / "dask/trials.csv"))) == strip(eg.read_trials(str(tmp_path / "whole/trials.csv")))


def test_the_other_commands_are_calls_too(human, mug, tmp_path):
    # localize --cloud, reach, experiment and the grasp picture, as the CLI does them.
    cloud = ROOT / "datasets/scenes/kinect_milk/scan.pcd"
    if cloud.exists():
        found = eg.localize_cloud(str(cloud), str(ROOT / "datasets/scenes/kinect_milk/models"))
        assert found["segmentation"] == "ok", found["reason"]
        milk = [o for o in found["objects"] if o["name"] == "milk" and o["source"] == "registration"]
        assert milk and milk[0]["confidence"] > 0.9  # the view confirms the pose
        assert milk[0]["symmetry"] in ("none", "discrete", "continuous", "spherical") and milk[0]["symmetry_description"]
        assert all(r["reason"] for r in found["rejected"])
    r = eg.reach(str(ROOT / "tests/pipelines/data/reach_box.yaml"), str(ROOT / "tests/pipelines/data/reach_box_grasps.json"))
    assert [g["grasp"] for g in r["reachable"]] == [1]
    assert r["failed"][0]["status"] == "no_ik"
    assert r["reachable"][0]["trajectory"]["arm"]["joint_names"][0] == "panda_joint1"
    e = eg.run_experiment("human", trials=1, budget=10.0, max_steps=3000)
    assert e["trials"] == 64 and len(e["stats"]) == 1
    g = eg.Planner(human, mug, threads=1, chains=1).plan(budget=60, max_steps=30000).grasps[0]
    eg.render_grasp(human, mug, g, str(tmp_path / "g.png"), 64)
    assert (tmp_path / "g.png").stat().st_size > 1000


def test_grasps_in_physics_simulator_planner_filter_and_the_command(tmp_path):
    # eigengrasp.Simulator, Planner(validate_in_simulation=) and simulate(): the same MuJoCo verdicts.
    barrett = eg.load_hand("barrett")
    can = eg.load_mesh("soup_can")
    planner = eg.Planner(barrett, can, threads=1, chains=1, seed=2, max_grasps=2, validate_in_simulation="force")
    r = planner.plan(budget=60, max_steps=40000)
    assert r.status == "found", r.reason
    sim = eg.Simulator(barrett, can)
    for g in r.grasps:
        out = sim.simulate_grasp(g)
        assert out["held"] and out["outcome"] == "held" and out["failed_direction"] is None
    # Without friction the same grasps do not hold.
    slippery = eg.Simulator(barrett, can, friction=0.0)
    g = r.grasps[0]
    assert not slippery.simulate(g.T_object_palm, g.posture)["held"]
    # The command's report over the fixture grasps file.
    rep = eg.simulate(str(ROOT / "tests/pipelines/data/barrett_can_grasps.json"))
    assert rep["format"] == "eigengrasp.simulation/2" and rep["summary"]["grasps"] == 4
    # With the file's contacts, as the command: every grasp squeezed with its balanced forces.
    assert [x["squeeze"]["recipe"] for x in rep["grasps"]] == ["balanced"] * 4
    assert rep["summary"]["held"] == sum(x["held"] for x in rep["grasps"])
    with pytest.raises(ValueError):
        eg.Simulator(barrett, can, protocol="sideways")
    with pytest.raises(ValueError):
        sim.simulate(np.eye(4) * 2.0, g.posture)


def test_planning_for_physics_on_the_simulated_shape(tmp_path):
    # simulated_shape(): the decomposition as one mesh; Planner(closure_friction=, min_epsilon=) keeps
    # only grasps that close with μ = 0.6 at ε ≥ 0.05, and the simulation tests them on that shape.
    barrett = eg.load_hand("barrett")
    can = eg.load_mesh("soup_can")
    shape = eg.simulated_shape(can)
    assert shape.vertices.shape[1] == 3 and shape.vertices.shape[0] >= 4
    r = eg.Planner(barrett, shape, threads=1, chains=1, seed=2, max_grasps=1, closure_friction=0.6,
                   min_epsilon=0.05).plan(budget=60, max_steps=40000)
    assert r.status == "found", r.reason
    assert r.grasps[0].epsilon >= 0.05
    out = eg.Simulator(barrett, can).simulate_grasp(r.grasps[0])
    assert out["outcome"] in ("held", "slipped", "ejected", "penetrating")
    assert out["penetration_m"] < 0.002
    with pytest.raises(ValueError):
        eg.Planner(barrett, shape, min_epsilon=2.0)
    # plan_for="physics" is the three in one (on the mesh given: it plans on its decomposition itself),
    # as `plan --for-physics`; its grasps carry their squeeze.
    p = eg.Planner(barrett, can, threads=1, chains=1, seed=2, max_grasps=1, plan_for="physics").plan(budget=60, max_steps=40000)
    assert p.status == "found", p.reason
    assert p.grasps[0].epsilon >= 0.05
    assert p.grasps[0].squeeze_recipe == "balanced"
    with pytest.raises(ValueError):
        eg.Planner(barrett, can, plan_for="fun")
    with pytest.raises(ValueError):
        eg.Planner(barrett, can, plan_on="voxels")


def test_new_hand_drafts_a_hand_that_loads_and_plans(tmp_path):
    # new_hand(): eigengrasp hand new from Python; the drafted file is an ordinary hand.
    rep = eg.new_hand(str(ROOT / "datasets/hands/panda_gripper/panda_gripper.urdf"), str(tmp_path / "jaw"), name="jaw")
    assert rep["format"] == "eigengrasp.hand_new/1" and rep["hand"] == "jaw"
    assert rep["parallel_jaw"] and rep["palm"] == "panda_hand"
    assert rep["plans"] and all(c["found"] for c in rep["checks"])
    hand = eg.load_hand(rep["yaml"])
    assert hand.posture_joints == ["panda_finger_joint1"]
    with pytest.raises(ValueError):
        eg.new_hand(str(ROOT / "datasets/hands/human20/human20.urdf"), str(tmp_path / "bad"), palm="wrist")


def test_dexgraspbench_grasps_out_and_in_through_their_npy(tmp_path):
    allegro, can = eg.load_hand("allegro"), eg.load_mesh("soup_can")
    planner = eg.Planner(allegro, eg.simulated_shape(can), threads=1, chains=1, seed=1, max_grasps=2, closure_friction=0.6, min_epsilon=0.05)
    r = planner.plan(budget=60, max_steps=40000)
    assert r.status == "found", r.reason
    g = r.grasps[0]
    assert g.squeeze.shape == g.posture.shape == g.closing_start.shape
    assert g.contact_forces.shape == (g.contacts, 3) and g.squeeze_recipe == "balanced"
    text = eg.dexgraspbench_json(allegro, r.grasps)
    eg.save_dexgraspbench_npy(tmp_path / "grasps.npy", text)
    back = eg.load_dexgraspbench_npy(tmp_path / "grasps.npy", json.loads(text)["joint_names"])
    rep = eg.simulate_dexgraspbench(back, "allegro", "soup_can", threads=1)
    assert rep["summary"]["grasps"] == len(r.grasps)
    assert all(x["squeeze"]["recipe"] == "given" for x in rep["grasps"])
    # The same grasps through the Simulator, with their own squeeze: the same verdicts.
    sim = eg.Simulator(allegro, can)
    assert [sim.simulate_grasp(x)["held"] for x in r.grasps] == [x["held"] for x in rep["grasps"]]
    with pytest.raises(ValueError):
        eg.simulate_dexgraspbench('{"joint_names": ["nope"], "grasp_qpos": [0]}', "allegro", "soup_can")
