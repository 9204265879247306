//! Composition of the grasping scene with MjSpec: a world (floor, pedestal, table,
//! container, object, lights, cameras) into which the arm (the Sawyer, the
//! floating mount or a described arm) is attached at the site `arm_mount`, and
//! the hand at the arm's mount site. The composed spec gets a keyframe `start`
//! and is compiled.

use std::path::Path;

use mujoco_rs::prelude::{Attach, MjModel, MjSpec, SpecElement, SpecItem};

use super::arm::{Arm, Base, floating_mount_mjcf};
use super::container::ContainerSpec;
use super::hand::Hand;
use super::handles::{Handles, OBJECT};
use super::object::{ObjectSpec, fmt_list};
use super::{SceneError, Start};

/// The Sawyer arm (MJCF, ours), embedded in the binary.
pub const SAWYER_MJCF: &str = include_str!("../../assets/models/sawyer.xml");
/// The right Allegro hand (MJCF, ours), embedded in the binary.
pub const ALLEGRO_MJCF: &str = include_str!("../../assets/models/allegro_right.xml");
/// Our three-digit hand (MJCF), embedded in the binary.
pub const TRI3_MJCF: &str = include_str!("../../assets/models/tri3.xml");
/// Our hand models by name, as a hand description's `model` names them.
pub const HAND_MODELS: [(&str, &str); 3] = [
    ("allegro_right", ALLEGRO_MJCF),
    ("tri3", TRI3_MJCF),
    ("penta5", include_str!("../../assets/models/penta5.xml")),
];

/// World position of the Sawyer base \[m\] (the course's scene).
pub const ARM_BASE: [f64; 3] = [0.34, -0.26, 0.91];
/// Name of the keyframe that holds the start state.
pub const START_KEY: &str = "start";

/// Physics options: timestep 0.004 s, implicitfast, elliptic cones, impratio 10,
/// Newton solver. 0.004 s is DexGraspBench's step (its `MjHO` scene, with
/// implicitfast, elliptic cones and impratio 10 too); the course's 0.002 s is
/// compared with it in `docs/benchmarks.md`, "Time step".
const OPTION: &str = r#"<option timestep="0.004" integrator="implicitfast" cone="elliptic" impratio="10" solver="Newton"/>"#;

/// The world MJCF: everything except the robot; the site `arm_mount` at the
/// arm's `base`, on top of a pedestal (a column from the floor) when it has one.
fn world_mjcf(
    object: &ObjectSpec,
    container: &ContainerSpec,
    base: Base,
) -> Result<String, SceneError> {
    let [bx, by, bz] = base.pos;
    let quat = fmt_list(&base.quat);
    let o = object.world_position();
    Ok(format!(
        r#"<mujoco model="dexgrasp">
  <compiler angle="radian" autolimits="true"/>
  {OPTION}
  <visual>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
    <quality shadowsize="2048"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.75 0.82 0.9" rgb2="0.2 0.25 0.3" width="64" height="64"/>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.42 0.44 0.46" rgb2="0.36 0.38 0.4" width="256" height="256"/>
    <material name="floor" texture="floor" texrepeat="6 6" reflectance="0.05"/>
    <material name="table" rgba="0.62 0.47 0.32 1"/>
    <material name="pedestal" rgba="0.18 0.18 0.2 1"/>
    <material name="container" rgba="0.2 0.45 0.75 1"/>
    <material name="object" rgba="0.95 0.75 0.1 1"/>
    {object_asset}
  </asset>
  <worldbody>
    <light name="key" pos="1.2 -1.0 3.0" dir="-0.2 0.3 -1" directional="true" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <geom name="floor" type="plane" size="3 3 0.05" material="floor"/>
    {pedestal}
    <body name="table" pos="1.0 -0.2 0.45">
      <geom name="table" type="box" size="0.3 0.6 0.45" friction="0.8 0.005 0.0001" material="table"/>
    </body>
    {container}
    {object}
    <camera name="front" pos="2.15 -0.2 1.8" mode="targetbody" target="object" fovy="55"/>
    <camera name="side" pos="0.95 -1.75 1.5" mode="targetbody" target="object" fovy="55"/>
    <camera name="closeup" pos="1.42 -0.62 1.22" mode="targetbody" target="object" fovy="45"/>
    <camera name="top" pos="{ox} {oy} 2.7" xyaxes="0 -1 0 1 0 0" fovy="55"/>
  </worldbody>
</mujoco>
"#,
        pedestal = if base.pedestal {
            format!(
                r#"<body name="pedestal" pos="{bx} {by} 0">
      <geom name="pedestal" type="cylinder" size="0.12 {ph}" pos="0 0 {ph}" material="pedestal"/>
      <site name="arm_mount" pos="0 0 {bz}" quat="{quat}"/>
    </body>"#,
                ph = bz / 2.0
            )
        } else {
            format!(r#"<site name="arm_mount" pos="{bx} {by} {bz}" quat="{quat}"/>"#)
        },
        container = container.body_mjcf(),
        object = object.body_mjcf()?,
        object_asset = object.asset_mjcf(),
        ox = fmt_list(&[o[0] - 0.25]),
        oy = fmt_list(&[o[1]]),
    ))
}

/// Parses embedded or user MJCF into a spec; `what` names it in errors.
pub(crate) fn parse(xml: &str, what: &str) -> Result<MjSpec, SceneError> {
    MjSpec::from_xml_string(xml).map_err(|e| SceneError::Model(format!("{what}: {e}")))
}

/// Attaches `child` (a whole spec) at the site `site` of `parent`.
fn attach_at_site(parent: &mut MjSpec, site: &str, child: &mut MjSpec) -> Result<(), SceneError> {
    let mount = parent
        .site_mut(site)
        .ok_or_else(|| SceneError::Model(format!("no site `{site}` to attach at")))?;
    mount
        .attach_by_deep_copy(child, "", "")
        .map_err(|e| SceneError::Model(format!("attaching at `{site}`: {e}")))
}

pub(crate) fn compile(spec: &mut MjSpec) -> Result<MjModel, SceneError> {
    spec.compile()
        .map_err(|e| SceneError::Model(format!("compile: {e}")))
}

/// The spec as self-contained MJCF text that stock MuJoCo loads.
pub(crate) fn save_mjcf(spec: &MjSpec) -> Result<String, SceneError> {
    let text = spec
        .save_xml_string(1 << 24)
        .map_err(|e| SceneError::Model(format!("saving MJCF: {e}")))?;
    Ok(name_anonymous_defaults(&text))
}

/// MuJoCo 3.17 saves the root default class of each spec attached without a
/// prefix as a nested `<default>` without a class name, which its own parser
/// then rejects ("empty class name"). Nothing refers to those classes, so
/// naming them `attached_1`, `attached_2`, … keeps the model as it is.
fn name_anonymous_defaults(mjcf: &str) -> String {
    let mut seen_root = false;
    let mut count = 0;
    let mut out = String::with_capacity(mjcf.len() + 64);
    for line in mjcf.split_inclusive('\n') {
        if line.trim() == "<default>" {
            if seen_root {
                count += 1;
                out += &line.replacen(
                    "<default>",
                    &format!("<default class=\"attached_{count}\">"),
                    1,
                );
                continue;
            }
            seen_root = true;
        }
        out += line;
    }
    out
}

/// DexGraspBench's simulation options (its `MjHO` scene): timestep 0.004 s,
/// implicitfast, elliptic cones, impratio 10, 2 no-slip iterations, gravity
/// disabled (`mjDSBL_GRAVITY`), the Newton solver as MuJoCo's default.
const FLOATING_OPTION: &str = r#"<option timestep="0.004" integrator="implicitfast" cone="elliptic" impratio="10" noslip_iterations="2"><flag gravity="disable"/></option>"#;

/// DexGraspBench's contact settings: sliding and torsional friction on every
/// geom (rolling friction left as it is) and the contact dimension 4.
pub const DEXGRASPBENCH_FRICTION: [f64; 2] = [0.6, 0.02];
/// `condim` of every geom in DexGraspBench's scene.
pub const DEXGRASPBENCH_CONDIM: i32 = 4;
/// `solref` (time constant \[s\], damping ratio) of every hand geom in DexGraspBench's scene.
pub const DEXGRASPBENCH_HAND_SOLREF: [f64; 2] = [0.005, 1.0];
/// The first three `solimp` values (d₀, d_width, width \[m\]) of every hand geom there.
pub const DEXGRASPBENCH_HAND_SOLIMP: [f64; 3] = [0.5, 0.99, 1e-4];
/// The object's mass in DexGraspBench's scene \[kg\], whatever the object.
pub const DEXGRASPBENCH_OBJECT_MASS: f64 = 0.1;
/// Name of the mocap body the floating hand's root is welded to.
pub const HAND_MOCAP: &str = "hand_mocap";
/// Name of the floating hand root's free joint.
pub const HAND_FREE_JOINT: &str = "hand_root";

/// The floating scene's world: DexGraspBench's options, the mocap body and the
/// hand's mount at `root` (x, y, z, qw, qx, qy, qz), the object, and the weld of
/// the hand's root to the mocap body with MuJoCo's default (soft) solref
/// (0.02 s, 1) and solimp (0.9, 0.95, 0.001, 0.5, 2), its relative pose taken
/// from `qpos0` (identity: both start at `root`), as DexGraspBench welds it;
/// `hand_root` names the hand's root body.
fn floating_mjcf(
    object: &ObjectSpec,
    root: &[f64; 7],
    hand_root: &str,
) -> Result<String, SceneError> {
    let (pos, quat) = (fmt_list(&root[..3]), fmt_list(&root[3..]));
    Ok(format!(
        r#"<mujoco model="dexgrasp_floating">
  <compiler angle="radian" autolimits="true"/>
  {FLOATING_OPTION}
  <visual>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <asset>
    <material name="object" rgba="0.95 0.75 0.1 1"/>
    {object_asset}
  </asset>
  <worldbody>
    <light name="key" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <body name="{HAND_MOCAP}" mocap="true" pos="{pos}" quat="{quat}"/>
    <site name="hand_mount" pos="{pos}" quat="{quat}"/>
    {object}
  </worldbody>
  <equality>
    <weld name="{HAND_MOCAP}" body1="{HAND_MOCAP}" body2="{hand_root}" solref="0.02 1" solimp="0.9 0.95 0.001 0.5 2"/>
  </equality>
</mujoco>
"#,
        object = object.body_mjcf()?,
        object_asset = object.asset_mjcf(),
    ))
}

/// Builds DexGraspBench's floating-hand scene: the Allegro hand alone (no arm,
/// no table), its root body on a free joint at `root` (a unit quaternion)
/// softly welded to the mocap body [`HAND_MOCAP`] there, and `object` (whose
/// mass the caller has set to [`DEXGRASPBENCH_OBJECT_MASS`]). Every geom gets friction
/// [`DEXGRASPBENCH_FRICTION`] and condim [`DEXGRASPBENCH_CONDIM`]; the hand's
/// geoms solref [`DEXGRASPBENCH_HAND_SOLREF`] and solimp
/// [`DEXGRASPBENCH_HAND_SOLIMP`]; the object's geom loses our contact priority
/// and stiff contact, taking MuJoCo's defaults (solref 0.02 s, 1; solimp 0.9,
/// 0.95, 0.001), as DexGraspBench's object does. The `start` keyframe holds the
/// hand open at `root`.
pub(crate) fn compose_floating(
    object: &ObjectSpec,
    root: &[f64; 7],
    description: &Hand,
) -> Result<Composed, SceneError> {
    let (mut hand, hand_root, alone) = hand_spec(description)?;
    if alone.body_jntnum()[1] > 0 {
        return Err(SceneError::Hand {
            hand: description.name().to_string(),
            reason: format!(
                "DexGraspBench's floating scene puts a free joint on the hand's root body, and `{hand_root}` has joints of its own: give a `root` without joints, or use our protocol"
            ),
        });
    }
    let mut spec = parse(&floating_mjcf(object, root, &hand_root)?, "floating scene")?;
    for geom in hand.geom_iter_mut() {
        geom.solref_mut()[..2].copy_from_slice(&DEXGRASPBENCH_HAND_SOLREF);
        geom.solimp_mut()[..3].copy_from_slice(&DEXGRASPBENCH_HAND_SOLIMP);
    }
    attach_at_site(&mut spec, "hand_mount", &mut hand)?;
    spec.body_mut(&hand_root)
        .ok_or_else(|| SceneError::Model(format!("no hand root body `{hand_root}`")))?
        .add_free_joint()
        .set_name(HAND_FREE_JOINT)
        .map_err(|e| SceneError::Model(format!("naming the hand's free joint: {e}")))?;
    for geom in spec.geom_iter_mut() {
        geom.friction_mut()[..2].copy_from_slice(&DEXGRASPBENCH_FRICTION);
        geom.set_condim(DEXGRASPBENCH_CONDIM);
    }
    let geom = spec
        .geom_mut(OBJECT)
        .ok_or_else(|| SceneError::Model(format!("no object geom `{OBJECT}`")))?;
    geom.set_priority(0);
    geom.solref_mut()[..2].copy_from_slice(&[0.02, 1.0]);
    geom.solimp_mut()
        .copy_from_slice(&[0.9, 0.95, 0.001, 0.5, 2.0]);
    finish(spec, (&[], &hand_root), object, description)
}

/// The hand model that `description` names: one of ours ([`HAND_MODELS`]) or
/// the user's MJCF file ([`Hand::model_file`], read by [`user_model`]); parsed
/// and readied for it ([`Hand::prepare`]), and the name of its root body (the
/// world's first child), which must not have a free joint (the arm or the
/// floating mount carries the hand); the root's own pose in its file is
/// dropped, so that the mount places it. Also the model compiled alone as its
/// file has it (readied too, the root's pose kept).
pub(crate) fn hand_spec(description: &Hand) -> Result<(MjSpec, String, MjModel), SceneError> {
    let read = || -> Result<MjSpec, SceneError> {
        let spec = match description.model_file() {
            Some(path) => user_model(path, "hand model")?,
            None => {
                let (name, mjcf) = our_hand_model(description)?;
                parse(mjcf, name)?
            }
        };
        match &description.description().root {
            Some(body) => rerooted(spec, body, description),
            None => Ok(spec),
        }
    };
    let mut alone = read()?;
    description.prepare(&mut alone)?;
    let model = compile(&mut alone)?;
    let root = model
        .id_to_name(mujoco_rs::prelude::MjtObjBase::mjOBJ_BODY, 1)
        .ok_or_else(|| SceneError::Hand {
            hand: description.name().to_string(),
            reason: "its model has no body".into(),
        })?
        .to_string();
    let world_bodies = (1..model.ffi().nbody as usize)
        .filter(|&b| model.body_parentid()[b] == 0)
        .count();
    if world_bodies > 1 || model.body_geomnum()[0] > 0 {
        return Err(SceneError::Hand {
            hand: description.name().to_string(),
            reason: format!(
                "its model's world holds more than the hand ({}): give a file whose world holds only the hand's root body (a hand file, not a scene that includes it)",
                super::world_contents(&model)
            ),
        });
    }
    if model.body_jntnum()[1] > 0
        && model.jnt_type()[model.body_jntadr()[1] as usize]
            == mujoco_rs::prelude::MjtJoint::mjJNT_FREE
    {
        return Err(SceneError::Hand {
            hand: description.name().to_string(),
            reason: format!(
                "its root body `{root}` has a free joint; remove it (the arm or the floating mount carries the hand)"
            ),
        });
    }
    let mut hand = read()?;
    // The mount places the root body: its own pose in its file is dropped.
    if let Some(body) = hand.body_mut(&root) {
        set_pose(body, [0.0; 3], [1.0, 0.0, 0.0, 0.0]);
    }
    description.prepare(&mut hand)?;
    Ok((hand, root, model))
}

/// The hand model cut at `body` (the description's `root`): a fresh spec
/// whose world holds a deep copy of that body's subtree, which brings the
/// actuators, tendons, sensors, contact pairs and excludes that refer to it;
/// the bodies above it are left out.
fn rerooted(mut spec: MjSpec, body: &str, description: &Hand) -> Result<MjSpec, SceneError> {
    let hand_error = |reason: String| SceneError::Hand {
        hand: description.name().to_string(),
        reason,
    };
    if body == "world" || spec.body(body).is_none() {
        let bodies: Vec<&str> = spec
            .body_iter()
            .map(|b| b.name())
            .filter(|n| !n.is_empty() && *n != "world")
            .collect();
        return Err(hand_error(format!(
            "root: no body `{body}` in the model (its bodies: {})",
            bodies.join(", ")
        )));
    }
    let child = spec
        .body_mut(body)
        .ok_or_else(|| hand_error(format!("root: no body `{body}`")))?;
    let mut fresh = parse("<mujoco/>", "the hand's root")?;
    fresh
        .world_body_mut()
        .add_frame()
        .attach_by_deep_copy(child, "", "")
        .map_err(|e| hand_error(format!("root: cutting the model at `{body}`: {e}")))?;
    Ok(fresh)
}

/// Sets `body`'s pose in its parent: position `pos`, unit quaternion `quat`
/// (its orientation in the file, in whatever form, replaced).
pub(crate) fn set_pose(
    body: &mut mujoco_rs::wrappers::mj_editing::MjsBody,
    pos: [f64; 3],
    quat: [f64; 4],
) {
    *body.pos_mut() = pos;
    *body.quat_mut() = quat;
    body.alt_mut().type_ = mujoco_rs::wrappers::mj_editing::MjtOrientation::mjORIENTATION_QUAT;
}

/// Our hand model that the description's `model` names; the error lists them.
pub(crate) fn our_hand_model(
    description: &Hand,
) -> Result<(&'static str, &'static str), SceneError> {
    let valid: Vec<&str> = HAND_MODELS.iter().map(|(n, _)| *n).collect();
    let wanted = description.description().model.as_deref();
    HAND_MODELS
        .iter()
        .find(|(n, _)| Some(*n) == wanted)
        .copied()
        .ok_or_else(|| SceneError::Hand {
            hand: description.name().to_string(),
            reason: format!(
                "`model = {wanted:?}` is not one of our hand models (valid: {}) nor an MJCF file (FILE.xml, relative to the description's folder)",
                valid.join(", ")
            ),
        })
}

/// A user's hand or arm model (`kind` names it in errors) read from `path` (at most
/// [`MAX_MODEL_BYTES`](crate::files::MAX_MODEL_BYTES) with its includes), its `<include>`s and
/// asset files resolved against the file's folder: every mesh, height field,
/// skin and texture file is made absolute (with the compiler's `meshdir` and
/// `texturedir`), so that the model attaches anywhere and an exported scene
/// loads in stock MuJoCo.
pub(crate) fn user_model(path: &Path, kind: &'static str) -> Result<MjSpec, SceneError> {
    let path = &super::model_file::checked_model_file(path, kind)?;
    let mut spec = MjSpec::from_xml(path).map_err(|e| {
        SceneError::Model(format!(
            "{}: {}",
            path.display(),
            super::one_line(&e.to_string())
        ))
    })?;
    let folder = path.parent().unwrap_or(Path::new("."));
    let (meshdir, texturedir) = (
        folder.join(spec.compiler().meshdir()),
        folder.join(spec.compiler().texturedir()),
    );
    let absolute = |dir: &Path, file: &str| -> Option<String> {
        (!file.is_empty() && Path::new(file).is_relative())
            .then(|| dir.join(file).display().to_string())
    };
    // Each asset kind is its own type with the same `file` accessors.
    macro_rules! make_absolute {
        ($assets:expr, $dir:expr) => {
            for asset in $assets {
                if let Some(f) = absolute($dir, asset.file()) {
                    asset.set_file(&f);
                }
            }
        };
    }
    make_absolute!(spec.mesh_iter_mut(), &meshdir);
    make_absolute!(spec.hfield_iter_mut(), &meshdir);
    make_absolute!(spec.skin_iter_mut(), &meshdir);
    make_absolute!(spec.texture_iter_mut(), &texturedir);
    spec.compiler_mut().set_meshdir("");
    spec.compiler_mut().set_texturedir("");
    Ok(spec)
}

/// The composed, compiled scene before it is wrapped in a [`super::Scene`].
pub(crate) struct Composed {
    pub model: MjModel,
    pub handles: Handles,
    pub start: Start,
    pub mjcf: String,
}

/// Builds the spec of the whole scene (robot, world, object, container): the
/// hand on the Sawyer at its pedestal, on the floating mount at the world's
/// origin, or on a described arm at its base and mount; adds the `start`
/// keyframe (the arm at `start`, in chain order) and compiles it.
pub(crate) fn compose(
    object: &ObjectSpec,
    container: &ContainerSpec,
    description: &Hand,
    arm: Arm,
    start: &[f64],
) -> Result<Composed, SceneError> {
    let mut spec = parse(&world_mjcf(object, container, arm.base())?, "scene")?;
    let (mut hand, hand_root, alone) = hand_spec(description)?;
    let (mut carrier, mount) = match arm {
        Arm::Sawyer => (parse(SAWYER_MJCF, "sawyer.xml")?, "hand_mount".into()),
        Arm::Floating => (
            parse(
                &floating_mount_mjcf(description, &alone, &hand_root)?,
                "floating mount",
            )?,
            "hand_mount".into(),
        ),
        Arm::Described(d) => d.carrier(&mut hand, &hand_root)?,
    };
    attach_at_site(&mut carrier, &mount, &mut hand)?;
    attach_at_site(&mut spec, "arm_mount", &mut carrier)?;
    finish(spec, (start, &hand_root), object, description)
}

/// Compiles `spec` once to resolve its handles (`hand` checked against it,
/// rooted at the attached hand model's root body `root`), adds the `start`
/// keyframe (the arm at `arm`, the hand open, `object` at its pose) and
/// compiles it again.
fn finish(
    mut spec: MjSpec,
    (arm, root): (&[f64], &str),
    object: &ObjectSpec,
    hand: &Hand,
) -> Result<Composed, SceneError> {
    let layout = compile(&mut spec)?;
    let handles = Handles::resolve_rooted(&layout, hand, Some(root))?;
    let start = Start::posture(&layout, &handles, arm, object)?;
    let key = spec.add_key();
    key.set_name(START_KEY)
        .map_err(|e| SceneError::Model(format!("naming the start keyframe: {e}")))?;
    key.set_qpos(&start.qpos);
    key.set_ctrl(&start.ctrl);
    let model = compile(&mut spec)?;
    let mjcf = save_mjcf(&spec)?;
    Ok(Composed {
        model,
        handles,
        start,
        mjcf,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_nested_anonymous_defaults_get_names() {
        let xml = "<default>\n  <default>\n    <default class=\"a\"/>\n  </default>\n  <default>\n  </default>\n</default>\n";
        let fixed = name_anonymous_defaults(xml);
        assert!(fixed.starts_with("<default>\n"));
        assert!(fixed.contains("<default class=\"attached_1\">"));
        assert!(fixed.contains("<default class=\"attached_2\">"));
        assert!(fixed.contains("<default class=\"a\"/>"));
    }
}
