"""eigengrasp: eigengrasp planning with operator targets and confidence.

The native part (eigengrasp._core) holds hands, meshes, the planner, the on-line planner, run and
eval; this package adds eval on a Dask cluster. docs/PYTHON.md has the tour.

    import eigengrasp as eg
    hand, mug = eg.load_hand("human20"), eg.load_mesh("mug")
    planner = eg.Planner(hand, mug, seed=1)
    result = planner.plan({"a1": (0.5, 0.9)}, budget=1.0)
    print(result.status, result.grasps[0].epsilon, result.grasps[0].T_object_palm)
"""
from pathlib import Path

from ._core import *  # noqa: F401,F403
from ._core import eval_trials, run_trial, write_trials, write_eval_report


def load_dexgraspbench_npy(path, joint_names):
    """DexGraspBench's grasp file (a NumPy .npy of a pickled dict: pregrasp_qpos, grasp_qpos, squeeze_qpos,
    obj_scale, obj_pose) as the JSON text `simulate_dexgraspbench` reads (docs/FORMATS.md).

    The file is a pickle: loading it runs whatever it holds, so load only files you trust. `joint_names`
    are the hand's joints in the order of the qpos after its 7 root values (the hand's MJCF order).
    """
    import json
    import numpy as np
    data = np.load(path, allow_pickle=True)
    if data.dtype == object and data.shape == ():
        data = data.item()
    if not isinstance(data, dict):
        raise ValueError(f"{path}: not a dict of DexGraspBench's fields")
    keep = ("pregrasp_qpos", "grasp_qpos", "squeeze_qpos", "obj_scale", "obj_pose")
    out = {"joint_names": list(joint_names)}
    for k in keep:
        if k in data:
            out[k] = np.asarray(data[k], dtype=float).tolist()
    return json.dumps(out)


def save_dexgraspbench_npy(path, grasps_json):
    """Our grasps in DexGraspBench's layout (`dexgraspbench_json`) as their .npy dict, batched: each qpos an
    N × (7 + joints) array, obj_scale and obj_pose per grasp, joint_names alongside."""
    import json
    import numpy as np
    j = json.loads(grasps_json)
    rows = j["grasps"]
    data = {k: np.array([g[k] for g in rows], dtype=float) for k in ("pregrasp_qpos", "grasp_qpos", "squeeze_qpos", "obj_scale", "obj_pose")}
    data["joint_names"] = list(j["joint_names"])
    np.save(path, data, allow_pickle=True)


__all__ = [n for n in dir() if not n.startswith("_")]


def _trial_row(dataset, index):
    # On a worker: the trial's row ('csv' is its trials.csv line); imports there, so a fresh worker process works.
    import eigengrasp
    return eigengrasp.run_trial(dataset, index)["csv"]


def eval_dask(dataset, out, client, shard=0, shards=1, report=True):
    """Runs the dataset's trials (this shard's) on a Dask cluster, then writes out/trials.csv and the report.

    `client` is a dask.distributed.Client: of a LocalCluster, or of a real cluster's scheduler
    (Client("tcp://scheduler:8786")): the same code serves both. Every worker must import eigengrasp
    (PYTHONPATH) and see the dataset's files at the same path. Each trial is one task; the rows come back
    in the trials' order, so the file is the same as a one-process `eigengrasp eval` of the shard.
    Returns the number of trials run.
    """
    dataset = str(Path(dataset).resolve())
    trials = eval_trials(dataset, shard, shards)
    first = shard  # this shard's trials are every shards-th of the whole, from `shard`
    indices = [first + k * shards for k in range(len(trials))]
    futures = client.map(_trial_row, [dataset] * len(indices), indices, pure=False)
    lines = client.gather(futures)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_trials(str(out / "trials.csv"), lines)
    if report:
        write_eval_report(str(out), dataset)
    return len(lines)
