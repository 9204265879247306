//! Drafting a hand description for an MJCF hand dexgrasp has never seen
//! (`dexgrasp hand describe`): the hand's subtree, one chain per digit, the
//! opposing digit and the palm axes from the geometry, an opening pre-shape,
//! the squeeze; each guess with the reason for it.

use std::f64::consts::FRAC_1_SQRT_2;
use std::path::Path;

use mujoco_rs::prelude::{MjData, MjModel, MjtJoint, MjtObjBase};

use super::SceneError;
use super::hand::{Axis, MAX_DIGITS, MIN_DIGITS};
use super::handles::{joint_actuator, model_couplings};
use crate::math::{Vec3, rotation_from_xmat};

/// Squeeze drafted for a hinge's servo \[rad\] (our Allegro's).
const HINGE_SQUEEZE: f64 = 0.1;
/// Squeeze drafted for a slide's servo \[m\].
const SLIDE_SQUEEZE: f64 = 0.005;
/// Closing effort drafted for a motor: this fraction of its force limit (1 in
/// its units when unlimited).
const MOTOR_CLOSE: f64 = 0.3;
/// Squeeze drafted for a motor: this fraction of its force limit, added.
const MOTOR_SQUEEZE: f64 = 0.1;

/// A drafted description: its TOML text (each guess as a comment line
/// `# guess: …` at the top) and the guesses.
#[derive(Debug, Clone, PartialEq)]
pub struct HandDraft {
    /// The description, as TOML.
    pub text: String,
    /// One line per guess, saying why.
    pub guesses: Vec<String>,
}

/// One digit as found: its chain's joints, tip geom and site.
struct Chain {
    name: String,
    joints: Vec<usize>,
    geom: usize,
    site: Option<usize>,
    opposes: bool,
}

/// Drafts a description of the hand in the MJCF file `path` (see the module
/// docs and `docs/hands.md`), its asset files taken from the file's folder;
/// the draft's `model` is `model` (the file as the description will name
/// it: relative to the description's folder). Errors: the file unreadable,
/// MuJoCo rejecting it, no palm with 2 to 5 jointed chains ending in
/// collision geoms.
pub fn describe_hand(path: &Path, model: &str) -> Result<HandDraft, SceneError> {
    let mut spec = super::compose::user_model(path, "hand model")?;
    let compiled = super::compose::compile(&mut spec)?;
    let stem = path
        .file_stem()
        .map_or("hand".into(), |s| s.to_string_lossy().to_string());
    draft(&compiled, (&stem, model))
}

/// A name as a TOML key: bare when it is only ASCII letters, digits, `_` and
/// `-`, else quoted (`"robot0:A_FFJ2"`).
fn toml_key(name: &str) -> String {
    let bare = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        name.to_string()
    } else {
        format!("{name:?}")
    }
}

fn name(model: &MjModel, kind: MjtObjBase, id: usize) -> String {
    model
        .id_to_name(kind, id)
        .map_or_else(|| format!("{kind:?} {id}"), str::to_string)
}

fn children(model: &MjModel) -> Vec<Vec<usize>> {
    let mut kids = vec![Vec::new(); model.ffi().nbody as usize];
    for b in 1..kids.len() {
        kids[model.body_parentid()[b] as usize].push(b);
    }
    kids
}

fn subtree(kids: &[Vec<usize>], root: usize) -> Vec<usize> {
    let mut out = vec![root];
    let mut i = 0;
    while i < out.len() {
        out.extend(&kids[out[i]]);
        i += 1;
    }
    out
}

/// Hinge and slide joints of `body`, in model order.
fn body_joints(model: &MjModel, body: usize) -> Vec<usize> {
    (0..model.ffi().njnt as usize)
        .filter(|&j| model.jnt_bodyid()[j] as usize == body)
        .filter(|&j| {
            matches!(
                model.jnt_type()[j],
                MjtJoint::mjJNT_HINGE | MjtJoint::mjJNT_SLIDE
            )
        })
        .collect()
}

/// The palm: down from the world while one child subtree alone holds joints;
/// the first body with two or more jointed children.
fn find_palm(model: &MjModel, kids: &[Vec<usize>]) -> Result<usize, SceneError> {
    let jointed = |b: usize| {
        subtree(kids, b)
            .iter()
            .any(|&c| !body_joints(model, c).is_empty())
    };
    let mut body = 0;
    loop {
        let next: Vec<usize> = kids[body].iter().copied().filter(|&c| jointed(c)).collect();
        match next.len() {
            1 => body = next[0],
            0 if body == 0 => {
                return Err(SceneError::Model(
                    "no hand: the model has no hinge or slide joints".into(),
                ));
            }
            0 => {
                return Err(SceneError::Model(format!(
                    "no hand: below body `{}` no two jointed chains branch",
                    name(model, MjtObjBase::mjOBJ_BODY, body)
                )));
            }
            _ => return Ok(body),
        }
        if body == 0 {
            return Ok(body);
        }
    }
}

/// The open pre-shape: each joint at 0, or at its range's end nearest 0 when
/// 0 is outside the range.
fn open_value(model: &MjModel, j: usize) -> f64 {
    let r = model.jnt_range()[j];
    if model.jnt_limited()[j] {
        0.0f64.clamp(r[0], r[1])
    } else {
        0.0
    }
}

/// The closed end: the range's end farther from the open value (open + 1 when unlimited).
fn closed_value(model: &MjModel, j: usize) -> f64 {
    let (open, r) = (open_value(model, j), model.jnt_range()[j]);
    match model.jnt_limited()[j] {
        true if (r[1] - open) >= (open - r[0]) => r[1],
        true => r[0],
        false => open + 1.0,
    }
}

/// Forward kinematics with the hand joints of `joints` at `value(j)`.
fn pose<'m>(
    model: &'m MjModel,
    joints: &[usize],
    value: impl Fn(usize) -> f64,
) -> MjData<&'m MjModel> {
    let mut data = MjData::new(model);
    for &j in joints {
        data.qpos_mut()[model.jnt_qposadr()[j] as usize] = value(j);
    }
    data.forward_kinematics();
    data
}

fn collides(model: &MjModel, g: usize) -> bool {
    model.geom_contype()[g] != 0 || model.geom_conaffinity()[g] != 0
}

/// A digit's chain under the palm child `top`: its farthest collision geom
/// from the palm, the joints on the path to it, a site on the tip's body.
fn chain(
    model: &MjModel,
    kids: &[Vec<usize>],
    data: &MjData<&MjModel>,
    palm: usize,
    top: usize,
) -> Option<Chain> {
    let p0 = Vec3::from(data.xpos()[palm]);
    let bodies = subtree(kids, top);
    let geom = (0..model.ffi().ngeom as usize)
        .filter(|&g| collides(model, g) && bodies.contains(&(model.geom_bodyid()[g] as usize)))
        .max_by(|&a, &b| {
            let d = |g: usize| (Vec3::from(data.geom_xpos()[g]) - p0).norm();
            d(a).total_cmp(&d(b))
        })?;
    let tip_body = model.geom_bodyid()[geom] as usize;
    let mut path = vec![tip_body];
    while *path.last()? != top {
        path.push(model.body_parentid()[*path.last()?] as usize);
    }
    path.reverse();
    let joints: Vec<usize> = path.iter().flat_map(|&b| body_joints(model, b)).collect();
    let g = Vec3::from(data.geom_xpos()[geom]);
    let site = (0..model.ffi().nsite as usize)
        .filter(|&s| model.site_bodyid()[s] as usize == tip_body)
        .min_by(|&a, &b| {
            let d = |s: usize| (Vec3::from(data.site_xpos()[s]) - g).norm();
            d(a).total_cmp(&d(b))
        });
    let body_name = name(model, MjtObjBase::mjOBJ_BODY, tip_body);
    (!joints.is_empty()).then_some(Chain {
        name: digit_name(&body_name),
        joints,
        geom,
        site,
        opposes: false,
    })
}

/// Drafts the description of the hand in `model`; `header` is its `name` and `model`.
fn draft(model: &MjModel, header: (&str, &str)) -> Result<HandDraft, SceneError> {
    let kids = children(model);
    let palm = find_palm(model, &kids)?;
    let hand_joints: Vec<usize> = subtree(&kids, palm)
        .iter()
        .flat_map(|&b| body_joints(model, b))
        .collect();
    let open = pose(model, &hand_joints, |j| open_value(model, j));
    let closed = pose(model, &hand_joints, |j| closed_value(model, j));
    let mut guesses = vec![format!(
        "palm body `{}`: the first body below which two or more jointed chains branch",
        name(model, MjtObjBase::mjOBJ_BODY, palm)
    )];
    let mut digits = digits_of(model, &kids, &open, palm, &mut guesses)?;
    let turn = rotation_from_xmat(&open.xmat()[palm]).inverse();
    let axes = palm_axes([&open, &closed], palm, &mut digits, &mut guesses)?;
    let mut text = palm_toml(model, palm, header, axes, &mut guesses);
    for d in &digits {
        text += &digit_toml(model, d, &mut guesses);
    }
    text += &open_toml(model, &hand_joints, &mut guesses);
    text += &close_toml(model, &digits, &open, &turn, axes, &mut guesses);
    let header: String = guesses.iter().map(|g| format!("# guess: {g}\n")).collect();
    Ok(HandDraft {
        text: header + "\n" + &text,
        guesses,
    })
}

/// The palm's child chains that are digits (2 to 5), with unique names.
fn digits_of(
    model: &MjModel,
    kids: &[Vec<usize>],
    open: &MjData<&MjModel>,
    palm: usize,
    guesses: &mut Vec<String>,
) -> Result<Vec<Chain>, SceneError> {
    let mut digits: Vec<Chain> = Vec::new();
    for &top in &kids[palm] {
        match chain(model, kids, open, palm, top) {
            Some(c) => digits.push(c),
            None => guesses.push(format!(
                "body `{}` is not a digit: no joint on the way to a collision geom",
                name(model, MjtObjBase::mjOBJ_BODY, top)
            )),
        }
    }
    if !(MIN_DIGITS..=MAX_DIGITS).contains(&digits.len()) {
        return Err(SceneError::Model(format!(
            "palm `{}` has {} digit chains ending in collision geoms; a hand has {MIN_DIGITS} to {MAX_DIGITS}",
            name(model, MjtObjBase::mjOBJ_BODY, palm),
            digits.len()
        )));
    }
    unique_names(&mut digits);
    Ok(digits)
}

/// Marks the opposing digit and finds the palm's (normal, fingers) axes from
/// the tips at the open and closed poses, each in that pose's palm frame (a
/// wrist that moves the palm between the two poses moves no tip).
fn palm_axes(
    [open, closed]: [&MjData<&MjModel>; 2],
    palm: usize,
    digits: &mut [Chain],
    guesses: &mut Vec<String>,
) -> Result<(Axis, Axis), SceneError> {
    let local = |data: &MjData<&MjModel>, g: usize| {
        rotation_from_xmat(&data.xmat()[palm]).inverse()
            * (Vec3::from(data.geom_xpos()[g]) - Vec3::from(data.xpos()[palm]))
    };
    let dirs: Vec<Vec3> = digits
        .iter()
        .map(|d| local(open, d.geom).normalize())
        .collect();
    let opposing = opposing_digit(&dirs);
    digits[opposing].opposes = true;
    guesses.push(format!(
        "digit `{}` opposes the others: its tip's direction from the palm is the most opposite to the mean of theirs",
        digits[opposing].name
    ));
    let others = |v: &dyn Fn(usize) -> Vec3| -> Vec3 {
        (0..digits.len()).filter(|&i| i != opposing).map(v).sum()
    };
    let fingers = Axis::nearest(&others(&|i| dirs[i]));
    let curl = others(&|i| local(closed, digits[i].geom) - local(open, digits[i].geom));
    let across = curl - fingers.vector() * fingers.vector().dot(&curl);
    if across.norm() < 1e-9 {
        return Err(SceneError::Model(
            "the fingers do not curl: no palm normal can be found".into(),
        ));
    }
    let normal = Axis::nearest(&across);
    guesses.push(format!(
        "palm axes: fingers `{}` (the mean direction of the other digits' tips), normal `{}` (where they curl to, from open to closed)",
        fingers.label(),
        normal.label()
    ));
    Ok((normal, fingers))
}

/// `name` and `[palm]`: the palm body's site (or the body), the axes, no shift.
/// The description's `name` and `model` (`header`) and its `[palm]` table.
fn palm_toml(
    model: &MjModel,
    palm: usize,
    (stem, hand_model): (&str, &str),
    (normal, fingers): (Axis, Axis),
    guesses: &mut Vec<String>,
) -> String {
    let palm_name = name(model, MjtObjBase::mjOBJ_BODY, palm);
    let site = (0..model.ffi().nsite as usize).find(|&s| model.site_bodyid()[s] as usize == palm);
    let frame = match site {
        Some(s) => {
            let n = name(model, MjtObjBase::mjOBJ_SITE, s);
            guesses.push(format!("palm site `{n}`: the palm body's site"));
            format!("site = {n:?}")
        }
        None => {
            let pos = palm_face(model, palm, normal);
            guesses.push(format!(
                "palm.body `{palm_name}`: the palm body has no site; one is added at pos {pos:?} (the centre of the face toward the normal of the box around its collision geoms)"
            ));
            format!("body = {palm_name:?}\npos = {pos:?}")
        }
    };
    guesses.push("palm.shift = 0: no shift across the palm (tune it to centre the opposing digit on the others)".into());
    format!(
        "name = {stem:?}\nmodel = {hand_model:?}\n\n[palm]\n{frame}\nnormal = \"{}\"\nfingers = \"{}\"\nshift = 0.0\n",
        normal.label(),
        fingers.label()
    )
}

/// A digit's name from its tip body's: without a namespace prefix (up to the
/// last `:` or `/`), up to the first `_`, without a trailing `distal` or `tip`
/// (`robot0:ffdistal` → `ff`, `ff_tip` → `ff`).
fn digit_name(body: &str) -> String {
    let local = body.rsplit([':', '/']).next().unwrap_or(body);
    let stem = local.split('_').next().unwrap_or(local);
    ["distal", "tip"]
        .iter()
        .find_map(|end| stem.strip_suffix(end).filter(|s| !s.is_empty()))
        .unwrap_or(stem)
        .to_string()
}

/// The centre of the `normal` face of the box, in the palm body's frame,
/// around its collision geoms' bounding boxes (`geom_aabb`), rounded to 0.1 mm;
/// the body's origin when it has none.
fn palm_face(model: &MjModel, palm: usize, normal: Axis) -> [f64; 3] {
    let (adr, num) = (
        model.body_geomadr()[palm].max(0) as usize,
        model.body_geomnum()[palm] as usize,
    );
    let corners: Vec<Vec3> = (adr..adr + num)
        .filter(|&g| model.geom_contype()[g] != 0 || model.geom_conaffinity()[g] != 0)
        .flat_map(|g| {
            let [cx, cy, cz, ex, ey, ez] = model.geom_aabb()[g];
            let q = model.geom_quat()[g];
            let turn = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                q[0], q[1], q[2], q[3],
            ));
            let at = Vec3::from(model.geom_pos()[g]);
            (0..8).map(move |k| {
                let s = |bit: usize, e: f64| if k & bit == 0 { -e } else { e };
                at + turn * Vec3::new(cx + s(1, ex), cy + s(2, ey), cz + s(4, ez))
            })
        })
        .collect();
    let Some(first) = corners.first() else {
        return [0.0; 3];
    };
    let (lo, hi) = corners
        .iter()
        .fold((*first, *first), |(lo, hi), c| (lo.inf(c), hi.sup(c)));
    let (centre, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
    let n = normal.vector();
    let face = centre + n.component_mul(&half);
    [0, 1, 2].map(|i| (face[i] * 1e4).round() / 1e4)
}

/// Digit names from their tip bodies' prefixes; `digit_k` where they repeat.
fn unique_names(digits: &mut [Chain]) {
    let names: Vec<String> = digits.iter().map(|d| d.name.clone()).collect();
    for (k, d) in digits.iter_mut().enumerate() {
        if names.iter().filter(|n| **n == d.name).count() > 1 || d.name.is_empty() {
            d.name = format!("digit_{k}");
        }
    }
}

/// The digit whose direction is the most opposite the mean of the others'.
fn opposing_digit(dirs: &[Vec3]) -> usize {
    let total: Vec3 = dirs.iter().sum();
    let score = |i: usize| dirs[i].dot(&((total - dirs[i]) / (dirs.len() - 1) as f64));
    (0..dirs.len())
        .min_by(|&a, &b| score(a).total_cmp(&score(b)))
        .unwrap_or(0)
}

fn quoted(names: impl Iterator<Item = String>) -> String {
    names
        .map(|n| format!("{n:?}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn digit_toml(model: &MjModel, d: &Chain, guesses: &mut Vec<String>) -> String {
    let geom = name(model, MjtObjBase::mjOBJ_GEOM, d.geom);
    let site = match d.site {
        Some(s) => name(model, MjtObjBase::mjOBJ_SITE, s),
        None => {
            guesses.push(format!(
                "digit `{}`: its tip body has no site; add one named `{}_tip` at the tip to the model",
                d.name, d.name
            ));
            format!("{}_tip", d.name)
        }
    };
    guesses.push(format!(
        "digit `{}`: tip geom `{geom}` (the chain's collision geom farthest from the palm), site `{site}` (nearest it on its body), {} joints on the way",
        d.name,
        d.joints.len()
    ));
    let joints = quoted(
        d.joints
            .iter()
            .map(|&j| name(model, MjtObjBase::mjOBJ_JOINT, j)),
    );
    let opposes = if d.opposes { "opposes = true\n" } else { "" };
    format!(
        "\n[[digit]]\nname = {:?}\nsite = {site:?}\ngeoms = [{geom:?}]\njoints = [{joints}]\n{opposes}",
        d.name
    )
}

fn open_toml(model: &MjModel, joints: &[usize], guesses: &mut Vec<String>) -> String {
    let mut text = "\n[open]\n".to_string();
    for &j in joints {
        let v = open_value(model, j);
        if v != 0.0 {
            text += &format!(
                "{} = {v}\n",
                toml_key(&name(model, MjtObjBase::mjOBJ_JOINT, j))
            );
        }
    }
    guesses.push(
        "open: every hand joint at 0, or at its range's end nearest 0 when 0 is outside it".into(),
    );
    text
}

/// Whether actuator `a` is a motor: a fixed gain and no bias.
fn is_motor(model: &MjModel, a: usize) -> bool {
    model.actuator_gaintype()[a] == mujoco_rs::prelude::MjtGain::mjGAIN_FIXED
        && model.actuator_biastype()[a] == mujoco_rs::prelude::MjtBias::mjBIAS_NONE
}

/// Motor `a`'s force limit toward `sign` (1 when unlimited).
fn motor_limit(model: &MjModel, a: usize, sign: f64) -> f64 {
    let [lo, hi] = model.actuator_forcerange()[a];
    match (model.actuator_forcelimited()[a], sign >= 0.0) {
        (false, _) => 1.0,
        (true, true) => hi,
        (true, false) => -lo,
    }
}

/// `[close]` and `[squeeze]`. The pressing actuators: those of each digit
/// hinge whose axis at the open pose lies within 45° of the flexion axis
/// normal × fingers (or each slide along the normal), toward its closed end.
/// Servos: position drive, each pressing one squeezed by [`HINGE_SQUEEZE`] or
/// [`SLIDE_SQUEEZE`]. Motors (every digit actuator one): torque drive, each
/// pressing one closing with [`MOTOR_CLOSE`] and squeezing with
/// [`MOTOR_SQUEEZE`] of its force limit.
fn close_toml(
    model: &MjModel,
    digits: &[Chain],
    open: &MjData<&MjModel>,
    turn: &nalgebra::Rotation3<f64>,
    (normal, fingers): (Axis, Axis),
    guesses: &mut Vec<String>,
) -> String {
    let (mut missing, mut coupled, mut actuators) = (Vec::new(), Vec::new(), Vec::new());
    let mut pressing: Vec<(usize, f64, f64)> = Vec::new();
    let flexion = normal.vector().cross(&fingers.vector());
    let leaders = model_couplings(model).unwrap_or_else(|e| {
        guesses.push(format!("couplings: none read: {e}"));
        Vec::new()
    });
    for &j in digits.iter().flat_map(|d| &d.joints) {
        let Some(a) = joint_actuator(model, j) else {
            let joint = name(model, MjtObjBase::mjOBJ_JOINT, j);
            match leaders.iter().find(|(f, _)| *f == j) {
                Some(&(_, l)) => coupled.push(format!(
                    "{joint} follows {}",
                    name(model, MjtObjBase::mjOBJ_JOINT, l)
                )),
                None => missing.push(joint),
            }
            continue;
        };
        actuators.push(a);
        let axis = turn * Vec3::from(open.xaxis()[j]);
        let (size, reference) = match model.jnt_type()[j] {
            MjtJoint::mjJNT_SLIDE => (SLIDE_SQUEEZE, normal.vector()),
            _ => (HINGE_SQUEEZE, flexion),
        };
        if axis.dot(&reference).abs() >= FRAC_1_SQRT_2 {
            let toward = (closed_value(model, j) - open_value(model, j)).signum();
            pressing.push((a, toward, size));
        }
    }
    let motors = !actuators.is_empty() && actuators.iter().all(|&a| is_motor(model, a));
    let line = |a: usize, value: f64| {
        format!(
            "{} = {value}\n",
            toml_key(&name(model, MjtObjBase::mjOBJ_ACTUATOR, a))
        )
    };
    let (drive, mut effort, mut squeeze) = (
        if motors { "torque" } else { "position" },
        String::new(),
        String::new(),
    );
    for &(a, toward, size) in &pressing {
        if motors {
            let limit = motor_limit(model, a, toward);
            effort += &line(a, MOTOR_CLOSE * limit * toward);
            squeeze += &line(a, MOTOR_SQUEEZE * limit * toward);
        } else {
            squeeze += &line(a, size * toward);
        }
    }
    guesses.push(if motors {
        format!(
            "close.drive = torque: every digit actuator is a motor (fixed gain, no bias); close.effort {MOTOR_CLOSE} and squeeze {MOTOR_SQUEEZE} of each force limit (1 when unlimited) toward the closed end, on the motors of the hinges about the flexion axis (normal × fingers, within 45° at the open pose) and of slides along the normal"
        )
    } else {
        format!(
            "squeeze: {HINGE_SQUEEZE} rad toward the closed end on the servos of the hinges about the flexion axis (normal × fingers, within 45° at the open pose), {SLIDE_SQUEEZE} m on slides along the normal"
        )
    });
    if !coupled.is_empty() {
        guesses.push(format!(
            "coupled joints (the model's joint equalities and narrow fixed tendons; no actuator of their own, synthesis derives them): {}",
            coupled.join(", ")
        ));
    }
    if missing.is_empty() {
        guesses.push(format!(
            "close.drive = {drive}: every digit joint that follows no other has an actuator of its own"
        ));
    } else {
        guesses.push(format!(
            "close.drive = {drive}, but joints {} have no actuator of their own: validation needs one on every joint that follows no other",
            missing.join(", ")
        ));
    }
    let effort = if motors {
        format!("\n[close.effort]\n{effort}")
    } else {
        String::new()
    };
    format!("\n[close]\ndrive = \"{drive}\"\n{effort}\n[squeeze]\n{squeeze}")
}

#[cfg(test)]
mod tests {
    #[test]
    fn digit_names_drop_namespaces_and_link_words() {
        for (body, name) in [
            ("robot0:ffdistal", "ff"),
            ("ff_tip", "ff"),
            ("left/th_distal", "th"),
            ("distal", "distal"),
            ("index", "index"),
        ] {
            assert_eq!(super::digit_name(body), name, "{body}");
        }
    }

    use super::*;
    use crate::scene::{Hand, ObjectSpec, Scene};

    fn allegro_draft() -> HandDraft {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/allegro_right.xml");
        describe_hand(&path, "x.xml").unwrap()
    }

    #[test]
    fn the_allegro_drafted_from_its_model_has_our_digits_thumb_and_palm_axes() {
        let draft = allegro_draft();
        let drafted = Hand::parse(&draft.text, "draft.toml").unwrap();
        let ours = Hand::allegro().unwrap();
        let (d, o) = (drafted.description(), ours.description());
        assert_eq!(d.digits, o.digits);
        assert_eq!(
            (d.palm.site.as_deref(), d.palm.normal, d.palm.fingers),
            (Some("palm"), o.palm.normal, o.palm.fingers)
        );
        assert_eq!(d.close, o.close);
        // The fingers' flexion joints are squeezed as ours are.
        let fingers = |m: &std::collections::BTreeMap<String, f64>| -> Vec<String> {
            m.keys().filter(|k| !k.starts_with("th")).cloned().collect()
        };
        assert_eq!(fingers(&d.squeeze), fingers(&o.squeeze));
        assert!(draft.guesses.len() >= 8 && draft.text.starts_with("# guess: palm body `palm`"));
        // The draft, naming our model, fits the composed scene.
        let text = draft
            .text
            .replace("model = \"x.xml\"", "model = \"allegro_right\"");
        let drafted = Hand::parse(&text, "draft.toml").unwrap();
        Scene::build_with(&ObjectSpec::builtin("ball").unwrap(), &drafted).unwrap();
    }

    #[test]
    fn a_model_without_two_jointed_chains_is_one_line() {
        let dir = std::env::temp_dir().join(format!("dexgrasp-describe-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("stick.xml");
        std::fs::write(
            &path,
            r#"<mujoco><worldbody><body name="a"><joint name="j"/><geom size="0.1"/></body></worldbody></mujoco>"#,
        )
        .unwrap();
        let e = describe_hand(&path, "x.xml").unwrap_err().to_string();
        assert!(
            e.contains("no two jointed chains branch") && !e.contains('\n'),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    /// tri3's draft has its description's digits, palm and squeezed joints;
    /// the squeeze's amount was reviewed (0.15 rad, measured, against the
    /// draft's 0.1).
    #[test]
    fn our_three_digit_hand_is_drafted_as_described() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/tri3.xml");
        let drafted =
            Hand::parse(&describe_hand(&path, "x.xml").unwrap().text, "tri3 draft").unwrap();
        let ours = Hand::builtin("tri3").unwrap();
        let (d, o) = (drafted.description(), ours.description());
        assert_eq!((&d.digits, &d.palm), (&o.digits, &o.palm));
        let keys =
            |m: &std::collections::BTreeMap<String, f64>| m.keys().cloned().collect::<Vec<_>>();
        assert_eq!(keys(&d.squeeze), keys(&o.squeeze));
        assert!(d.squeeze.values().all(|&v| v == 0.1), "{:?}", d.squeeze);
        assert!(o.squeeze.values().all(|&v| v == 0.15), "{:?}", o.squeeze);
    }

    /// penta5's draft names its digits, palm and squeeze as ours, and no
    /// coupled joint's actuator (they have none).
    #[test]
    fn our_five_digit_hand_is_drafted_as_described_with_its_couplings() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/penta5.xml");
        let draft = describe_hand(&path, "x.xml").unwrap().text;
        assert!(
            draft.contains("ff_j1 follows ff_j2, mf_j1 follows mf_j2"),
            "{draft}"
        );
        let drafted = Hand::parse(&draft, "penta5 draft").unwrap();
        let ours = Hand::builtin("penta5").unwrap();
        let (d, o) = (drafted.description(), ours.description());
        assert_eq!(
            (&d.digits, &d.palm.site, d.palm.normal),
            (&o.digits, &o.palm.site, o.palm.normal)
        );
        let names =
            |m: &std::collections::BTreeMap<String, f64>| m.keys().cloned().collect::<Vec<_>>();
        assert_eq!(names(&d.squeeze), names(&o.squeeze));
        assert!(
            d.squeeze
                .keys()
                .all(|k| !k.ends_with("_j1") || k == "th_j1")
        );
    }

    /// A hand whose actuators are motors is drafted with the torque drive:
    /// tri3 with its servos turned into motors (gain 1, ±1 N·m) closes with
    /// 0.3 N·m and squeezes 0.1 N·m more on the joints tri3's description
    /// squeezes.
    #[test]
    fn a_hand_of_motors_is_drafted_with_the_torque_drive() {
        let tri3 = include_str!("../../assets/models/tri3.xml");
        let servo = r#"biastype="affine" gainprm="6" biasprm="0 -6 -0.25""#;
        assert!(tri3.contains(servo));
        let motors = tri3.replace(servo, r#"biastype="none" gainprm="1" biasprm="0 0 0""#);
        let dir = std::env::temp_dir().join(format!("dexgrasp-motors-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("tri3_motors.xml");
        std::fs::write(&path, motors).unwrap();
        let draft = describe_hand(&path, "x.xml").unwrap().text;
        let hand = Hand::parse(&draft, "motors").unwrap();
        let d = hand.description();
        assert_eq!(d.close.drive, crate::scene::Drive::Torque, "{draft}");
        let ours = Hand::builtin("tri3").unwrap();
        let keys =
            |m: &std::collections::BTreeMap<String, f64>| m.keys().cloned().collect::<Vec<_>>();
        assert_eq!(keys(&d.close.effort), keys(&ours.description().squeeze));
        assert_eq!(keys(&d.squeeze), keys(&ours.description().squeeze));
        assert!(
            d.close.effort.values().all(|&e| (e - 0.3).abs() < 1e-12),
            "{draft}"
        );
        assert!(
            d.squeeze.values().all(|&e| (e - 0.1).abs() < 1e-12),
            "{draft}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
