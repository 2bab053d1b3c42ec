#!/usr/bin/env python3
"""Forward kinematics by MuJoCo itself, for the cross-check in tests/it/kinematics.rs.

Reads one JSON object on standard input: {"model": PATH TO robot.xml, "poses": [{JOINT NAME:
DEGREES, ...}, ...]} (joints not named are 0), and writes one JSON object on standard output:
{"mass": total kg, "poses": [...]}, per pose {"bodies": [{"name": NAME, "pos": [x, y, z], "quat":
[w, x, y, z]}, ...], "sites": [{"name": NAME, "pos": [x, y, z]}, ...], "com": [x, y, z]}: every
body (in MuJoCo's order, without the world; names may be empty), every site and the whole
robot's centre of mass (the root body's subtree) in the frame of the root body, in metres. The root
keeps the pose the model gives it. Runs with the project's Python environment (.venv, made by
scripts/setup-python; MuJoCo comes with the server).
"""
import json
import math
import sys

import mujoco
import numpy as np


def main():
    request = json.load(sys.stdin)
    model = mujoco.MjModel.from_xml_path(request["model"])
    data = mujoco.MjData(model)
    root = 1  # body 0 is the world
    out = {"mass": float(sum(model.body_mass)), "poses": []}
    for pose in request["poses"]:
        data.qpos[:] = model.qpos0
        for name, degrees in pose.items():
            joint = model.joint(name)
            data.qpos[model.jnt_qposadr[joint.id]] = math.radians(degrees)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        origin = data.xpos[root].copy()
        rot = data.xmat[root].reshape(3, 3).copy()
        root_quat = data.xquat[root].copy()
        inverse = np.zeros(4)
        mujoco.mju_negQuat(inverse, root_quat)

        def local(p):
            return [float(v) for v in rot.T @ (p - origin)]

        bodies = []
        for b in range(1, model.nbody):
            quat = np.zeros(4)
            mujoco.mju_mulQuat(quat, inverse, data.xquat[b])
            bodies.append({"name": model.body(b).name, "pos": local(data.xpos[b]), "quat": [float(v) for v in quat]})
        sites = [{"name": model.site(s).name, "pos": local(data.site_xpos[s])} for s in range(model.nsite)]
        out["poses"].append({"bodies": bodies, "sites": sites, "com": local(data.subtree_com[root])})
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
