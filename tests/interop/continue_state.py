"""Continues a dexgrasp state in stock MuJoCo.

Usage: continue_state.py SCENE.xml STATE.json STEPS OUT.json

Loads the exported scene with MuJoCo's own Python bindings, puts the data in
the state file's arrays (time, qpos, qvel, ctrl, act, warm start), steps STEPS
times and writes {"time", "qpos", "qvel"} to OUT.json.
"""
import json
import sys

import mujoco


def main() -> None:
    scene, state_path, steps, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
    model = mujoco.MjModel.from_xml_path(scene)
    data = mujoco.MjData(model)
    with open(state_path) as f:
        state = json.load(f)
    if state.get("format") != "dexgrasp-state" or state.get("version") != 1:
        sys.exit(f"{state_path}: not a dexgrasp-state v1 file")
    arrays = state["arrays"]
    data.time = arrays["time"]
    data.qpos[:] = arrays["qpos"]
    data.qvel[:] = arrays["qvel"]
    data.ctrl[:] = arrays["ctrl"]
    data.act[:] = arrays["act"]
    data.qacc_warmstart[:] = arrays["qacc_warmstart"]
    mujoco.mj_forward(model, data)
    mujoco.mj_step(model, data, steps)
    with open(out, "w") as f:
        json.dump({"time": data.time, "qpos": data.qpos.tolist(), "qvel": data.qvel.tolist()}, f)


if __name__ == "__main__":
    main()
