//! # dexgrasp
//!
//! Multi-fingered grasping in MuJoCo: any hand described by data (ours: Allegro, 3 and 5
//! digits), on an arm (ours: Sawyer, fr7) or floating; synthesis, validation, datasets.
//!
//! Data flows one way, and the modules follow it:
//!
//! | module | holds | uses |
//! |---|---|---|
//! | [`files`] | size-capped reads of input files, atomic writes of output files | std |
//! | [`math`] | rotations, rotation vectors, small helpers | nalgebra |
//! | [`random`] | the rule for deterministic randomness: [`random::seeded_rng`] | rand_chacha |
//! | [`scene`] | the only MuJoCo user: robot and object models, composition, named handles, simulation state, export, rendering | math, mujoco-rs |
//! | [`ik`] | Levenberg–Marquardt inverse kinematics for several sites at once | scene, math |
//! | [`quality`] | contacts, friction cones, grasp matrix, Q+, Q−, Ferrari–Canny ε (pure mathematics) | nalgebra |
//! | [`synthesis`] | pre-grasp by IK, then the hand's joint-space objective: exact distances, then force closure | scene, ik, quality |
//! | [`validate`] | staged grasp execution through the servos, IK-planned lift and hold, the disturbance test | scene, ik |
//! | [`record`] | grasp records: write, read, replay | scene, synthesis, validate |
//! | [`dataset`] | grasp datasets: draws, Parquet rows, shards, resume, merge, summary | experiments, record |
//! | [`experiments`] | the demo and its report | everything above |
//!
//! The command-line program `dexgrasp` is a thin layer over this library.
//!
//! The method with its formulas, every measurement and every file format are in
//! the repository's `docs/method.md`, `docs/benchmarks.md` and `docs/formats.md`;
//! `examples/` holds runnable programs that use this API.
#![warn(missing_docs)]

pub mod dataset;
pub mod experiments;
pub mod files;
pub mod ik;
pub mod math;
pub mod quality;
pub mod random;
pub mod record;
pub mod scene;
pub mod synthesis;
pub mod validate;
