"""Probe: is the lopsided gait an artefact of MuJoCo's heightfield triangulation? The committed teacher on
the flat evaluation level, once on the flat heightfield, once with the terrain geom turned into a plane."""
import sys, json
import mujoco, numpy as np, torch
from pathlib import Path
from pipeline.env.core import LocomotionCore
from pipeline.evaluation.episodes import run_episodes, summarize
from pipeline.params import load_params
from pipeline.scene import TERRAIN_GEOM
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains
torch.set_num_threads(1)
params = load_params(Path("params.yaml"))
params = params.model_copy(update={"env": params.env.model_copy(update={"num_threads": 1})})
terrains = load_terrains(Path("data/terrain"), "eval")
assert float(np.abs(terrains.levels["flat"].heights).max()) == 0.0
teacher = TeacherPolicy(Path("data/teacher"))
episodes, seeds = 64, (30000, 31000)
original = LocomotionCore._configured
def plane(self, model):
    model = original(self, model)
    gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TERRAIN_GEOM)
    model.geom_type[gid] = mujoco.mjtGeom.mjGEOM_PLANE
    model.geom_size[gid] = (0.0, 0.0, 1.0)
    model.geom_rbound[gid] = 0.0
    return model
out = {}
for ground in ("heightfield", "plane"):
    if ground == "plane":
        LocomotionCore._configured = plane
    for seed in seeds:
        s = summarize(run_episodes(teacher, params.env, terrains, "flat", episodes, seed))
        out[f"{ground}/{seed}"] = {k: s[k] for k in ("forward_velocity", "fall_rate", "contact_fraction", "distance")}
        print(ground, seed, out[f"{ground}/{seed}"], flush=True)
LocomotionCore._configured = original
json.dump(out, open(sys.argv[1], "w"), indent=2)
