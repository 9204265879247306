"""Checks a `dexgrasp export dexgraspbench` folder with stock NumPy and MuJoCo.

Usage: python check_dexgraspbench_export.py DIR

For every grasp of DIR/manifest.json it checks that

- `np.load(file, allow_pickle=True).item()` is a dict with exactly DexGraspBench's
  keys: `obj_path` (a str naming a folder with `info/simplified.json` and
  `urdf/meshes/*.obj`), `obj_scale` (a float, 1), `obj_pose` (7) and
  `pregrasp_qpos`, `grasp_qpos`, `squeeze_qpos` (7 + number of hand joints), all
  float64 arrays of finite numbers with unit quaternions;
- the hand MJCF loads with `mujoco.MjModel.from_xml_path`, its joints in the
  manifest's order, its root body the manifest's, at the origin;
- with a free joint added above the hand's root (as DexGraspBench adds one to the
  attached hand), `qpos = grasp_qpos` and `mj_kinematics` put the palm site at the
  record's `palm_pose` (plus the manifest's frame offset) and the fingertip sites at
  the manifest's fingertips, to 1e-6 m (and 1e-6 in the rotation matrix);
- when the record's scene file (`<label>_scene.xml`, written by `grasp --out`) is
  beside the record, the whole scene in stock MuJoCo with the record's joint values
  puts the palm and fingertip sites at the same places;
- each object's mesh compiles in MuJoCo and its volume is the one in its info file.

Prints one line per grasp; on any failure prints every failure and exits 1.
"""

import json
import os
import sys

import mujoco
import numpy as np

KEYS = {"obj_path", "obj_scale", "obj_pose", "pregrasp_qpos", "grasp_qpos", "squeeze_qpos"}
TOL = 1e-6
failures = []


def fail(where, what):
    failures.append(f"{where}: {what}")


def check(cond, where, what):
    if not cond:
        fail(where, what)
    return cond


def close(a, b, tol=TOL):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and float(np.max(np.abs(a - b), initial=0.0)) <= tol


def quat_matrix(q):
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, dtype=float))
    return m


def floating_hand(model_path, root_body):
    """The hand with a free joint on the attached world body above its root."""
    spec = mujoco.MjSpec()
    hand = mujoco.MjSpec.from_file(model_path)
    body = spec.worldbody.add_frame().attach_body(hand.worldbody, "hand-", "")
    body.add_freejoint(name="hand_root")
    model = spec.compile()
    root = model.body("hand-" + root_body)
    if not close(model.body_pos[root.id], np.zeros(3), 0.0) or not close(
        model.body_quat[root.id], [1, 0, 0, 0], 0.0
    ):
        fail(model_path, f"the root body {root_body} is not at its free joint's frame")
    return model, mujoco.MjData(model)


def check_hand(out, manifest):
    hand = manifest["hand"]
    path = os.path.join(out, hand["model"])
    model = mujoco.MjModel.from_xml_path(path)
    names = [model.joint(j).name for j in range(model.njnt)]
    check(names == hand["joints"], path, f"joints {names} are not the manifest's {hand['joints']}")
    roots = [model.body(b).name for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    check(roots == [hand["root_body"]], path, f"world's children {roots}, not [{hand['root_body']}]")
    root = model.body(hand["root_body"]).id
    check(
        close(model.body_pos[root], np.zeros(3), 0.0) and close(model.body_quat[root], [1, 0, 0, 0], 0.0),
        path,
        "the root body is not at the origin with the identity orientation",
    )
    check(os.path.isfile(os.path.join(out, hand["config"])), path, "no hand config beside it")
    return path


def check_object(out, entry):
    where = f"object {entry['name']}"
    folder = os.path.join(out, entry["path"])
    with open(os.path.join(folder, "info", "simplified.json")) as f:
        info = json.load(f)
    volume = info["mass"] / (info["density"] * info["scale"] ** 3)
    check(abs(volume - entry["volume"]) <= 1e-12, where, f"info volume {volume}, manifest {entry['volume']}")
    spec = mujoco.MjSpec()
    spec.add_mesh(name="piece", file=os.path.join(out, entry["mesh"]))
    spec.worldbody.add_body(name="o").add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="piece", density=1.0)
    model = spec.compile()
    check(model.nmesh == 1 and model.mesh_vertnum[0] > 0, where, "the mesh did not compile")
    # Mass at density 1 is MuJoCo's volume of the mesh.
    check(abs(model.body_mass[1] - volume) <= 1e-6 * volume, where, f"MuJoCo's volume {model.body_mass[1]}, info {volume}")


def check_grasp(out, manifest, entry, fk):
    where = entry["file"]
    hand = manifest["hand"]
    n = 7 + len(hand["joints"])
    data = np.load(os.path.join(out, entry["file"]), allow_pickle=True).item()
    if not check(isinstance(data, dict), where, f"holds a {type(data).__name__}, not a dict"):
        return
    check(set(data) == KEYS, where, f"keys {sorted(data)}, expected {sorted(KEYS)}")
    if not KEYS <= set(data):
        return
    check(isinstance(data["obj_path"], str), where, "obj_path is not a str")
    check(os.path.isdir(data["obj_path"]), where, f"obj_path {data['obj_path']} is not a folder")
    check(os.path.isfile(os.path.join(data["obj_path"], "info", "simplified.json")), where, "no info/simplified.json")
    meshes = os.path.join(data["obj_path"], "urdf", "meshes")
    check(os.path.isdir(meshes) and any(f.endswith(".obj") for f in os.listdir(meshes)), where, "no urdf/meshes/*.obj")
    check(isinstance(data["obj_scale"], float) and data["obj_scale"] == 1.0, where, f"obj_scale {data['obj_scale']!r}")
    for key, size in [("obj_pose", 7), ("pregrasp_qpos", n), ("grasp_qpos", n), ("squeeze_qpos", n)]:
        v = data[key]
        ok = isinstance(v, np.ndarray) and v.dtype == np.float64 and v.shape == (size,)
        if not check(ok, where, f"{key} is {type(v).__name__} {getattr(v, 'dtype', '')} {getattr(v, 'shape', '')}, expected float64 ({size},)"):
            return
        check(np.all(np.isfinite(v)), where, f"{key} has non-finite numbers")
        check(abs(np.linalg.norm(v[3:7]) - 1.0) <= 1e-9, where, f"{key}'s quaternion has norm {np.linalg.norm(v[3:7])}")
    check(close(data["obj_pose"], entry["obj_pose"], 0.0), where, "obj_pose differs from the manifest's")
    for key in ["pregrasp_qpos", "squeeze_qpos"]:
        check(close(data[key][:7], data["grasp_qpos"][:7], 0.0), where, f"{key}'s root pose is not grasp_qpos's")

    with open(entry["record"]) as f:
        record = json.load(f)
    offset = np.array(manifest["frame_offset"])
    check(record["joints"]["hand"] == hand["joints"], where, "the record's hand joints are not the manifest's")
    check(close(data["grasp_qpos"][7:], record["grasp"], 0.0), where, "grasp_qpos's joints are not the record's grasp")
    check(close(data["pregrasp_qpos"][7:], record["pregrasp"], 0.0), where, "pregrasp_qpos's joints are not the record's")
    check(close(data["squeeze_qpos"][7:], record["squeeze"], 0.0), where, "squeeze_qpos's joints are not the record's")
    check(close(data["obj_pose"][:3], np.array(record["object"]["pose"][:3]) + offset, 1e-12), where, "obj_pose is not the record's")

    # The floating hand at grasp_qpos.
    model, d = fk
    d.qpos[:] = data["grasp_qpos"]
    mujoco.mj_kinematics(model, d)
    palm = d.site("hand-" + hand["palm_site"])
    want = np.array(record["palm_pose"])
    check(close(palm.xpos, want[:3] + offset), where, f"palm site at {palm.xpos}, record {want[:3] + offset}")
    check(close(palm.xmat, quat_matrix(want[3:])), where, "palm site orientation differs from the record's")
    tips = {s: d.site("hand-" + s).xpos.copy() for s in hand["fingertip_sites"]}
    for s, p in tips.items():
        check(close(p, entry["fingertips"][s]), where, f"{s} at {p}, synthesis {entry['fingertips'][s]}")

    # The whole scene in stock MuJoCo, when its file is beside the record.
    scene = os.path.join(os.path.dirname(entry["record"]), f"{record['label']}_scene.xml")
    if not os.path.isfile(scene):
        return "floating hand checked"
    m = mujoco.MjModel.from_xml_path(scene)
    sd = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, sd, m.key("start").id)
    values = {**record["synthesis"]["arm_joints"], **record["synthesis"]["hand_joints"]}
    for name, value in values.items():
        sd.qpos[m.jnt_qposadr[m.joint(name).id]] = value
    mujoco.mj_kinematics(m, sd)
    check(close(sd.site(hand["palm_site"]).xpos + offset, palm.xpos), where, "the scene's palm site is elsewhere")
    for s, p in tips.items():
        check(close(sd.site(s).xpos + offset, p), where, f"the scene's {s} is elsewhere")
    return "floating hand and whole scene checked"


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: check_dexgraspbench_export.py DIR")
    out = sys.argv[1]
    with open(os.path.join(out, "manifest.json")) as f:
        manifest = json.load(f)
    if manifest.get("format") != "dexgrasp-dexgraspbench-export" or not manifest.get("grasps"):
        sys.exit(f"{out}/manifest.json: not an export with grasps")
    model_path = check_hand(out, manifest)
    fk = floating_hand(model_path, manifest["hand"]["root_body"])
    for entry in manifest["objects"]:
        check_object(out, entry)
    for entry in manifest["grasps"]:
        before = len(failures)
        try:
            how = check_grasp(out, manifest, entry, fk)
        except Exception as e:  # a missing file, a bad pickle: one failure, go on
            fail(entry["file"], f"{type(e).__name__}: {e}")
            continue
        if len(failures) == before:
            print(f"{entry['file']}: {how}")
    if failures:
        print("\n".join(failures), file=sys.stderr)
        sys.exit(1)
    print(f"{len(manifest['grasps'])} grasps, {len(manifest['objects'])} objects: ok")


if __name__ == "__main__":
    main()
