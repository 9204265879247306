//! A whole simulation state, and the state file that stock MuJoCo can continue
//! from.
//!
//! [`StateFile`] (format `dexgrasp-state`, version 1) holds the time, `qpos`,
//! `qvel` and `ctrl` twice: by name (joints and actuators, as a person reads
//! them) and as MuJoCo's flat arrays (sizes nq, nv, nu, na), so that with the
//! exported scene of the same run `d.qpos[:] = arrays.qpos`,
//! `d.qvel[:] = arrays.qvel`, `d.ctrl[:] = arrays.ctrl`, `d.act[:] = arrays.act`,
//! `d.qacc_warmstart[:] = arrays.qacc_warmstart`, `d.time = time` continues
//! the simulation exactly.

use std::collections::BTreeMap;

use mujoco_rs::prelude::{MjModel, MjtJoint, MjtObjBase};
use serde::{Deserialize, Serialize};

use super::state::{JointValue, JointValues};
use super::{Data, SceneError};

/// The `format` field of a state file.
pub const STATE_FORMAT: &str = "dexgrasp-state";
/// The version of the state file this build writes and reads.
pub const STATE_VERSION: u32 = 1;

/// The state of a simulation: what MuJoCo needs to continue it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SimulationState {
    /// Simulated time \[s\].
    pub time: f64,
    /// Joint positions (size nq).
    pub qpos: Vec<f64>,
    /// Joint velocities (size nv).
    pub qvel: Vec<f64>,
    /// Actuator targets (size nu).
    pub ctrl: Vec<f64>,
    /// Actuator activations (size na; empty for servos without state).
    pub act: Vec<f64>,
    /// The constraint solver's warm start, the last step's accelerations (size
    /// nv): without it a continued simulation differs in the last digits.
    pub qacc_warmstart: Vec<f64>,
}

impl SimulationState {
    /// The state of `data`.
    pub fn of(data: &Data) -> Self {
        Self {
            time: data.time(),
            qpos: data.qpos().to_vec(),
            qvel: data.qvel().to_vec(),
            ctrl: data.ctrl().to_vec(),
            act: data.act().to_vec(),
            qacc_warmstart: data.qacc_warmstart().to_vec(),
        }
    }

    /// Puts `data` in this state and runs `mj_forward`; the sizes must be the model's.
    pub fn restore(&self, data: &mut Data) -> Result<(), SceneError> {
        let sizes = [
            ("qpos", self.qpos.len(), data.qpos().len()),
            ("qvel", self.qvel.len(), data.qvel().len()),
            ("ctrl", self.ctrl.len(), data.ctrl().len()),
            ("act", self.act.len(), data.act().len()),
            (
                "qacc_warmstart",
                self.qacc_warmstart.len(),
                data.qvel().len(),
            ),
        ];
        for (what, found, expected) in sizes {
            if found != expected {
                return Err(SceneError::JointValues(format!(
                    "state: {what} has {found} values, the model {expected}"
                )));
            }
        }
        data.reset();
        data.set_time(self.time);
        data.qpos_mut().copy_from_slice(&self.qpos);
        data.qvel_mut().copy_from_slice(&self.qvel);
        data.ctrl_mut().copy_from_slice(&self.ctrl);
        data.act_mut().copy_from_slice(&self.act);
        data.qacc_warmstart_mut()
            .copy_from_slice(&self.qacc_warmstart);
        data.forward();
        Ok(())
    }

    /// The state file of this state in `model` (names from the model).
    pub fn to_file(&self, model: &MjModel) -> StateFile {
        let actuators = (0..model.ffi().nu as usize)
            .filter_map(|a| {
                let name = model.id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a)?;
                Some((name.to_string(), self.ctrl[a]))
            })
            .collect();
        StateFile {
            format: STATE_FORMAT.into(),
            version: STATE_VERSION,
            time: self.time,
            qpos: JointValues::from_qpos(model, &self.qpos),
            qvel: joint_velocities(model, &self.qvel),
            ctrl: actuators,
            arrays: self.clone(),
        }
    }
}

/// A state as `{label}_final_state.json` holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateFile {
    /// Always [`STATE_FORMAT`].
    pub format: String,
    /// [`STATE_VERSION`].
    pub version: u32,
    /// Simulated time \[s\].
    pub time: f64,
    /// Joint positions by joint name (what `--qpos` reads).
    pub qpos: JointValues,
    /// Joint velocities by joint name: a number for a hinge or slide joint
    /// \[rad/s or m/s\], 6 numbers (linear, then angular, as MuJoCo orders
    /// them) for a free joint, 3 for a ball joint.
    pub qvel: JointValues,
    /// Actuator targets by actuator name (in the actuator's units).
    pub ctrl: BTreeMap<String, f64>,
    /// The same state as MuJoCo's flat arrays.
    pub arrays: SimulationState,
}

impl StateFile {
    /// Checks the format and version, as a reader of this build understands them.
    pub fn check(&self) -> Result<(), SceneError> {
        if self.format != STATE_FORMAT || self.version != STATE_VERSION {
            return Err(SceneError::JointValues(format!(
                "state file: format `{}` version {} (this build reads `{STATE_FORMAT}` version {STATE_VERSION})",
                self.format, self.version
            )));
        }
        Ok(())
    }
}

/// Number of `qvel` coordinates of a joint type.
fn qvel_width(kind: MjtJoint) -> usize {
    match kind {
        MjtJoint::mjJNT_FREE => 6,
        MjtJoint::mjJNT_BALL => 3,
        _ => 1,
    }
}

/// Every named joint's velocities, read from `qvel`.
fn joint_velocities(model: &MjModel, qvel: &[f64]) -> JointValues {
    let mut map = BTreeMap::new();
    for j in 0..model.ffi().njnt as usize {
        let Some(name) = model.id_to_name(MjtObjBase::mjOBJ_JOINT, j) else {
            continue;
        };
        let adr = model.jnt_dofadr()[j] as usize;
        let value = match qvel_width(model.jnt_type()[j]) {
            1 => JointValue::Scalar(qvel[adr]),
            width => JointValue::List(qvel[adr..adr + width].to_vec()),
        };
        map.insert(name.to_string(), value);
    }
    JointValues(map)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectSpec, Scene};

    /// A state written to a file and restored continues bit for bit like the
    /// original simulation.
    #[test]
    fn restored_state_continues_exactly() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let mut data = scene.start_data();
        data.ctrl_mut()[0] += 0.05;
        for _ in 0..50 {
            data.step();
        }
        let file = SimulationState::of(&data).to_file(scene.model());
        let text = serde_json::to_string(&file).unwrap();
        let read: StateFile = serde_json::from_str(&text).unwrap();
        read.check().unwrap();
        let mut copy = scene.start_data();
        read.arrays.restore(&mut copy).unwrap();
        for _ in 0..50 {
            data.step();
            copy.step();
        }
        assert_eq!(data.qpos(), copy.qpos());
        assert_eq!(data.qvel(), copy.qvel());
        assert!(data.qvel().iter().any(|v| v.abs() > 1e-6), "the arm moved");
        assert_eq!(read.qvel.0.len(), read.qpos.0.len());
        assert!(matches!(&read.qvel.0["object"], JointValue::List(v) if v.len() == 6));
        assert_eq!(read.ctrl.len(), scene.model().ffi().nu as usize);
    }

    #[test]
    fn wrong_sizes_are_rejected() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let mut data = scene.start_data();
        let mut state = SimulationState::of(&data);
        state.qvel.pop();
        let err = state.restore(&mut data).unwrap_err().to_string();
        assert!(err.contains("qvel has"), "{err}");
    }
}
