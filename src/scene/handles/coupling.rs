//! Coupled hand joints: a joint that follows another through a MuJoCo joint
//! equality, `<equality><joint joint1="F" joint2="L" polycoef="a0 a1 0 0 0"/>`,
//! or through a limited fixed tendon of the two joints with a narrow range (at
//! most [`MAX_TENDON_PLAY`] of play), as the Shadow hand's distal joint follows
//! its middle one. Such a joint needs no actuator of its own, and synthesis
//! derives it from the joint it follows.

use mujoco_rs::prelude::{MjModel, MjtEq, MjtObjBase, MjtWrap};

use super::RobotJoint;

/// A hand joint that follows another: q = offset + ratio · q_leader, both in
/// their joints' units (rad for hinges, m for slides).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    /// The following joint: its index in `Handles::hand_joints`.
    pub joint: usize,
    /// The joint it follows: its index in `Handles::hand_joints`.
    pub leader: usize,
    /// dq/dq_leader (MuJoCo's a1), never 0.
    pub ratio: f64,
    /// q at q_leader = 0: q₀ + a0 − a1·q_leader₀, q₀ the joints' `qpos0`.
    pub offset: f64,
}

impl Coupling {
    /// The following joint's value when its leader is at `leader`.
    pub fn follow(&self, leader: f64) -> f64 {
        self.offset + self.ratio * leader
    }

    /// The leader's values for which the follower stays within `range`: the
    /// preimage of `range` under [`Self::follow`], (lo, hi) ordered.
    pub fn leader_range(&self, range: (f64, f64)) -> (f64, f64) {
        let (a, b) = (
            (range.0 - self.offset) / self.ratio,
            (range.1 - self.offset) / self.ratio,
        );
        (a.min(b), a.max(b))
    }
}

/// Largest |a2|, |a3|, |a4| of a joint equality read as linear.
const LINEAR: f64 = 1e-12;

/// Most play a limited fixed tendon of two hand joints may leave the
/// following joint (its range's width ÷ |the follower's coefficient|) to be
/// read as a coupling \[rad, or m for slides\]: 0.35 rad is 20°; the Shadow
/// hand's J0–J1 tendons leave 0.28 rad. Wider tendons are limits, not couplings.
pub const MAX_TENDON_PLAY: f64 = 0.35;

/// The couplings among `hand_joints` that the model's active joint equalities
/// hold, each read as MuJoCo states it: q₁ − q₁₀ = a0 + a1 (q₂ − q₂₀) (joint1
/// follows joint2; q₀ from `qpos0`). Errors, one line each: an equality that
/// fixes a hand joint alone (no joint2), couples it to a joint outside the
/// hand, is not linear (a2…a4 ≠ 0) or has a1 = 0; a joint that follows two
/// joints, or follows a joint that itself follows one; a leader whose range
/// leaves its follower no value within the follower's range. Then the
/// [`tendon_couplings`].
pub(super) fn couplings(
    model: &MjModel,
    hand_joints: &[RobotJoint],
) -> Result<Vec<Coupling>, String> {
    let index = |id: i32| hand_joints.iter().position(|j| j.id.0 as i32 == id);
    let name = |id: i32| {
        model
            .id_to_name(MjtObjBase::mjOBJ_JOINT, id.max(0) as usize)
            .unwrap_or("?")
            .to_string()
    };
    let mut found: Vec<Coupling> = Vec::new();
    for e in 0..model.ffi().neq as usize {
        if model.eq_type()[e] != MjtEq::mjEQ_JOINT || !model.eq_active0()[e] {
            continue;
        }
        let (j1, j2) = (model.eq_obj1id()[e], model.eq_obj2id()[e]);
        let Some(joint) = index(j1) else {
            continue;
        };
        let what = format!("the joint equality on `{}`", name(j1));
        let leader = index(j2).ok_or_else(|| {
            if j2 < 0 {
                format!("{what} fixes it alone: only a joint that follows another hand joint is supported")
            } else {
                format!("{what} couples it to `{}`, which is not a hand joint", name(j2))
            }
        })?;
        let a = model.eq_data()[e];
        if a[2..5].iter().any(|c| c.abs() > LINEAR) || a[1] == 0.0 {
            return Err(format!(
                "{what}: polycoef {} {} {} {} {} is not a linear coupling (a1 ≠ 0, a2 = a3 = a4 = 0)",
                a[0], a[1], a[2], a[3], a[4]
            ));
        }
        let q0 = model.qpos0();
        let (q10, q20) = (
            q0[hand_joints[joint].qpos_adr],
            q0[hand_joints[leader].qpos_adr],
        );
        found.push(Coupling {
            joint,
            leader,
            ratio: a[1],
            offset: q10 + a[0] - a[1] * q20,
        });
    }
    found.extend(tendon_couplings(model, hand_joints));
    check(&found, hand_joints)?;
    Ok(found)
}

/// The couplings that limited fixed tendons hold: a tendon of exactly two hand
/// joints, length L = c_f·q_f + c_l·q_l within [lo, hi] (MuJoCo's fixed
/// tendon, q the joints' positions), whose play (hi − lo) ÷ |c_f| is at most
/// [`MAX_TENDON_PLAY`], holds q_f = ((lo + hi)/2 − c_l·q_l) ÷ c_f at the middle
/// of its range. The follower f is the joint without an actuator, or, when
/// both or neither have one, the one farther down the tree.
fn tendon_couplings(model: &MjModel, hand_joints: &[RobotJoint]) -> Vec<Coupling> {
    let index = |id: i32| hand_joints.iter().position(|j| j.id.0 as i32 == id);
    let (adr, num) = (model.tendon_adr(), model.tendon_num());
    let mut found = Vec::new();
    for t in 0..model.ffi().ntendon as usize {
        if !model.tendon_limited()[t] || num[t] != 2 {
            continue;
        }
        let w = adr[t] as usize;
        let wraps = [w, w + 1];
        if wraps
            .iter()
            .any(|&k| model.wrap_type()[k] != MjtWrap::mjWRAP_JOINT)
        {
            continue;
        }
        let [Some(a), Some(b)] = wraps.map(|k| index(model.wrap_objid()[k])) else {
            continue;
        };
        let (ca, cb) = (model.wrap_prm()[w], model.wrap_prm()[w + 1]);
        let a_follows = match (
            hand_joints[a].actuator.is_some(),
            hand_joints[b].actuator.is_some(),
        ) {
            (false, true) => true,
            (true, false) => false,
            _ => hand_joints[a].id.0 > hand_joints[b].id.0,
        };
        let ((f, cf), (l, cl)) = if a_follows {
            ((a, ca), (b, cb))
        } else {
            ((b, cb), (a, ca))
        };
        let [lo, hi] = model.tendon_range()[t];
        if cf == 0.0 || cl == 0.0 || (hi - lo) / cf.abs() > MAX_TENDON_PLAY {
            continue;
        }
        found.push(Coupling {
            joint: f,
            leader: l,
            ratio: -cl / cf,
            offset: 0.5 * (lo + hi) / cf,
        });
    }
    found
}

/// Each joint follows at most one, no leader follows, and every leader keeps
/// its followers within their ranges somewhere in its own.
fn check(found: &[Coupling], joints: &[RobotJoint]) -> Result<(), String> {
    for (i, c) in found.iter().enumerate() {
        let name = |k: usize| joints[k].name.as_str();
        if found[..i].iter().any(|o| o.joint == c.joint) {
            return Err(format!(
                "joint `{}` follows two joints (equalities or tendons): it may follow one",
                name(c.joint)
            ));
        }
        if let Some(o) = found.iter().find(|o| o.joint == c.leader) {
            return Err(format!(
                "joint `{}` follows `{}`, which itself follows `{}`: couple it to `{}` directly",
                name(c.joint),
                name(c.leader),
                name(o.leader),
                name(o.leader)
            ));
        }
    }
    for k in 0..joints.len() {
        let (lo, hi) = free_range(found, joints, k);
        if lo > hi {
            return Err(format!(
                "joint `{}`: no value in its range [{}, {}] keeps the joints that follow it within theirs",
                joints[k].name, joints[k].range.0, joints[k].range.1
            ));
        }
    }
    Ok(())
}

/// Hand joint `k`'s range narrowed so that every joint following it stays
/// within its own range: its range ∩ each follower's [`Coupling::leader_range`].
pub(super) fn free_range(found: &[Coupling], joints: &[RobotJoint], k: usize) -> (f64, f64) {
    found
        .iter()
        .filter(|c| c.leader == k)
        .fold(joints[k].range, |(lo, hi), c| {
            let (a, b) = c.leader_range(joints[c.joint].range);
            (lo.max(a), hi.min(b))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::JointId;

    fn joint(k: usize, range: (f64, f64)) -> RobotJoint {
        RobotJoint {
            id: JointId(k),
            name: format!("j{k}"),
            qpos_adr: k,
            dof_adr: k,
            range,
            hinge: true,
            actuator: None,
        }
    }

    #[test]
    fn a_follower_moves_by_ratio_and_offset_and_bounds_its_leader() {
        let c = Coupling {
            joint: 1,
            leader: 0,
            ratio: 0.5,
            offset: 0.1,
        };
        assert!((c.follow(0.8) - 0.5).abs() < 1e-12);
        let (lo, hi) = c.leader_range((0.0, 0.6));
        assert!((lo + 0.2).abs() < 1e-12 && (hi - 1.0).abs() < 1e-12);
        let joints = [joint(0, (0.0, 1.6)), joint(1, (0.0, 0.6))];
        let (lo, hi) = free_range(&[c], &joints, 0);
        assert!((lo - 0.0).abs() < 1e-12 && (hi - 1.0).abs() < 1e-12);
        // A negative ratio orders the preimage.
        let flipped = Coupling {
            ratio: -1.0,
            offset: 0.0,
            ..c
        };
        assert_eq!(flipped.leader_range((0.0, 0.5)), (-0.5, 0.0));
    }

    /// A palm with three hinges in a chain, and `equality` inside `<equality>`.
    fn model(equality: &str) -> (MjModel, Vec<RobotJoint>) {
        model_with(equality, "")
    }

    /// [`model`] with `tendon` inside `<tendon>`.
    fn model_with(equality: &str, tendon: &str) -> (MjModel, Vec<RobotJoint>) {
        let xml = format!(
            r#"<mujoco><compiler angle="radian"/><worldbody><body name="palm"><geom size="0.01"/>
              <body name="a"><joint name="a" range="0 1.5"/><geom size="0.01"/>
                <body name="b"><joint name="b" range="0 1.5"/><geom size="0.01"/>
                  <body name="c"><joint name="c" range="0 1.5"/><geom size="0.01"/></body>
                </body>
              </body></body></worldbody><equality>{equality}</equality>
              <tendon>{tendon}</tendon></mujoco>"#
        );
        let model = MjModel::from_xml_string(&xml).unwrap();
        let joints = (0..3)
            .map(|j| super::super::robot_joint(&model, j))
            .collect();
        (model, joints)
    }

    #[test]
    fn couplings_are_read_from_the_models_joint_equalities() {
        let (m, joints) = model(r#"<joint joint1="c" joint2="b" polycoef="0.1 0.5 0 0 0"/>"#);
        let found = couplings(&m, &joints).unwrap();
        assert_eq!(found.len(), 1);
        let c = found[0];
        assert_eq!((c.joint, c.leader), (2, 1));
        assert!((c.ratio - 0.5).abs() < 1e-12 && (c.offset - 0.1).abs() < 1e-12);
        // Inactive equalities and other kinds couple nothing.
        let (m, joints) = model(
            r#"<joint joint1="c" joint2="b" active="false"/><connect body1="a" body2="c" anchor="0 0 0"/>"#,
        );
        assert!(couplings(&m, &joints).unwrap().is_empty());
        let cases = [
            (
                r#"<joint joint1="c" joint2="b" polycoef="0 1 0.2 0 0"/>"#,
                "is not a linear coupling",
            ),
            (r#"<joint joint1="c"/>"#, "fixes it alone"),
            (
                r#"<joint joint1="c" joint2="b"/><joint joint1="b" joint2="a"/>"#,
                "`c` follows `b`, which itself follows `a`",
            ),
        ];
        for (equality, expected) in cases {
            let (m, joints) = model(equality);
            let e = couplings(&m, &joints).unwrap_err();
            assert!(e.contains(expected) && !e.contains('\n'), "{expected}: {e}");
        }
    }

    #[test]
    fn narrow_limited_fixed_tendons_couple_and_wide_ones_do_not() {
        // The Shadow hand's J1c: 0.00705 q_c − 0.00805 q_b within ±0.001 (0.28 rad of play).
        let narrow = r#"<fixed limited="true" range="-0.001 0.001">
            <joint joint="c" coef="0.00705"/><joint joint="b" coef="-0.00805"/></fixed>"#;
        let wide = r#"<fixed limited="true" range="-0.007 0.03">
            <joint joint="c" coef="0.00705"/><joint joint="b" coef="0.00805"/></fixed>"#;
        let unlimited = r#"<fixed><joint joint="c" coef="1"/><joint joint="a" coef="-1"/></fixed>"#;
        let (m, joints) = model_with("", &format!("{narrow}{wide}{unlimited}"));
        let found = couplings(&m, &joints).unwrap();
        assert_eq!(found.len(), 1, "{found:?}");
        let c = found[0];
        // No joint has an actuator: the one farther down the tree (c) follows.
        assert_eq!((c.joint, c.leader), (2, 1));
        assert!((c.ratio - 0.00805 / 0.00705).abs() < 1e-12 && c.offset.abs() < 1e-12);
        // The leader's range keeps the follower within [0, 1.5].
        let (lo, hi) = free_range(&found, &joints, 1);
        assert!(lo.abs() < 1e-12 && (hi - 1.5 / c.ratio).abs() < 1e-9);
        // A tendon beside a joint equality on the same joint: it follows two.
        let (m, joints) = model_with(r#"<joint joint1="c" joint2="a"/>"#, narrow);
        let e = couplings(&m, &joints).unwrap_err();
        assert!(e.contains("`c` follows two joints"), "{e}");
    }

    #[test]
    fn chains_doubles_and_unreachable_ranges_are_errors() {
        let joints = [
            joint(0, (0.0, 1.0)),
            joint(1, (0.0, 1.0)),
            joint(2, (0.0, 1.0)),
        ];
        let c = |joint, leader, offset| Coupling {
            joint,
            leader,
            ratio: 1.0,
            offset,
        };
        assert!(check(&[c(1, 0, 0.0)], &joints).is_ok());
        let e = check(&[c(1, 0, 0.0), c(2, 1, 0.0)], &joints).unwrap_err();
        assert!(
            e.contains("`j2` follows `j1`, which itself follows `j0`"),
            "{e}"
        );
        let e = check(&[c(1, 0, 0.0), c(1, 2, 0.0)], &joints).unwrap_err();
        assert!(e.contains("follows two joints"), "{e}");
        let e = check(&[c(1, 0, 2.0)], &joints).unwrap_err();
        assert!(e.contains("joint `j0`: no value in its range"), "{e}");
    }
}
