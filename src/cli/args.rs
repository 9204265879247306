//! The command line: subcommands and their raw arguments.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use dexgrasp::ik::IkSettings;
use dexgrasp::synthesis::SynthesisSettings;

/// Multi-fingered grasping in MuJoCo: grasp synthesis, validation in physics and datasets, for any hand described by data, on an arm or floating.
#[derive(Debug, Parser)]
#[command(name = "dexgrasp", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Build the scene, print a summary, optionally export it as MJCF.
    Scene {
        #[command(flatten)]
        scene: SceneArgs,
        /// Write the composed scene as self-contained MJCF (with keyframe `start`).
        #[arg(long, value_name = "FILE.xml")]
        export: Option<PathBuf>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Render a picture of the scene offscreen (EGL).
    Render {
        #[command(flatten)]
        scene: SceneArgs,
        /// Camera name (composed scenes have front, side, top, closeup).
        #[arg(long, default_value = "front")]
        camera: String,
        /// Output PNG file.
        #[arg(long, value_name = "FILE.png")]
        out: PathBuf,
        /// Joint values to show, as JSON: {"joint name": value, "object": [x,y,z,qw,qx,qy,qz]}.
        #[arg(long, value_name = "FILE.json")]
        qpos: Option<PathBuf>,
        /// Picture width [px], at most 1280.
        #[arg(long, default_value_t = 640)]
        width: u32,
        /// Picture height [px], at most 960.
        #[arg(long, default_value_t = 480)]
        height: u32,
    },
    /// Solve inverse kinematics for site targets given in a JSON file.
    Ik {
        #[command(flatten)]
        scene: SceneArgs,
        /// Targets: {"sites": [{"name": "palm", "position": [x,y,z], "quaternion": [w,x,y,z]}],
        /// "initial": {"joint": value}}, or a list of such sets.
        #[arg(long, value_name = "FILE.json")]
        targets: PathBuf,
        /// Which joints may move: arm, hand or all.
        #[arg(long, default_value = "all")]
        joints: String,
        /// Iteration budget per target set, over all restarts.
        #[arg(long, default_value_t = IkSettings::default().max_iterations)]
        max_iterations: usize,
        /// Seeded restarts after a stall, within the budgets (0: one descent
        /// from the initial values only).
        #[arg(long, default_value_t = IkSettings::default().max_restarts)]
        restarts: usize,
        /// Wall-clock budget per target set [ms], on top of the iteration budget
        /// (then the answer depends on the machine's speed) [default: none].
        #[arg(long)]
        budget_ms: Option<f64>,
        /// Seed of the restarts.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Render the (first) solution with the targets marked.
        #[arg(long, value_name = "FILE.png")]
        render: Option<PathBuf>,
        /// Camera for --render.
        #[arg(long, default_value = "front")]
        camera: String,
    },
    /// Evaluate a grasp's contacts: Q+, Q−, Ferrari–Canny ε, rank, force closure.
    Quality {
        /// Contacts: {"mu": 0.5, "cone_edges": 8, "center": [0,0,0], "torque_scale": 1,
        /// "contacts": [{"position": [..], "normal": [..], "tangent": [..]}]}.
        #[arg(long, value_name = "FILE.json")]
        contacts: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Synthesise a grasp of the object (pre-grasp by IK, then the hand's objective).
    Grasp {
        #[command(flatten)]
        scene: SceneArgs,
        #[command(flatten)]
        synthesis: SynthesisArgs,
        #[command(flatten)]
        run: RunArgs,
    },
    /// Pick and place: synthesise a grasp, lift, carry the object over the
    /// container, open the hand, and check that it comes to rest inside.
    Place {
        #[command(flatten)]
        scene: SceneArgs,
        #[command(flatten)]
        synthesis: SynthesisArgs,
        /// Write pictures (grasp, object at rest in the container), the loss curve,
        /// a GIF from the lift to the rest, the scene and the final state here.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// The starting-height table: per height, a grasp by our synthesis (palm
    /// distances searched from the height down) and by the seed's method (at
    /// exactly that height), in parallel.
    Sweep {
        #[command(flatten)]
        scene: SceneArgs,
        /// Starting heights [m], comma-separated.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "0.12,0.13,0.14,0.16,0.18"
        )]
        heights: Vec<f64>,
        /// Shift of the palm target along the fingers [m].
        #[arg(long, default_value_t = SynthesisSettings::default().palm_offset, allow_hyphen_values = true)]
        palm_offset: f64,
        #[command(flatten)]
        run: RunArgs,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchCommand,
    },
    /// Validate a grasp record again (same scene, grasp and settings) and
    /// compare the verdict with the recorded one; exit 1 when they differ.
    Replay {
        /// The record (`{label}.grasp.json`, written by grasp, place and
        /// `bench grasp --records`).
        #[arg(value_name = "FILE.grasp.json")]
        record: PathBuf,
        /// Which disturbance test: ours (the replay and its comparison), or
        /// DexGraspBench's in its floating-hand scene, or both.
        #[arg(long, value_enum, default_value = "ours")]
        protocol: Protocol,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Grasp datasets: many grasps per object, synthesised, validated, in Parquet.
    Dataset {
        #[command(subcommand)]
        what: DatasetCommand,
    },
    /// Export grasp records for other tools.
    Export {
        #[command(subcommand)]
        what: ExportCommand,
    },
    /// Hand descriptions (docs/hands.md).
    Hand {
        #[command(subcommand)]
        what: HandCommand,
    },
    /// Run the demo: every built-in object, hold in physics, pictures, report.md.
    Demo {
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// The hand, and what carries it.
        #[command(flatten)]
        robot: RobotArgs,
    },
}

/// Which validation protocol runs on a grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Protocol {
    /// Ours: lift, hold, and our disturbance test (after DexGraspBench's).
    Ours,
    /// DexGraspBench's disturbance test as it specifies it, in its floating-hand scene.
    #[value(name = "dexgraspbench")]
    DexGraspBench,
    /// Both, on the same grasp.
    Both,
}

impl Protocol {
    /// Whether our validation runs.
    pub fn ours(self) -> bool {
        self != Protocol::DexGraspBench
    }

    /// Whether DexGraspBench's test runs.
    pub fn dexgraspbench(self) -> bool {
        self != Protocol::Ours
    }
}

/// Which scene: ours with an object, or a user's MJCF.
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// The object: ball, cube, our non-convex and thin objects mug, bowl,
    /// bracket, torus, banana, plate, slab, sphere:r=…, box:hx=…,hy=…,hz=…,
    /// cylinder:r=…,h=…, capsule:r=…,h=…, ellipsoid:a=…,b=…,c=… (metres),
    /// mesh:PATH[,scale=S][,up=x|y|z|-x|-y|-z] (OBJ/STL, decomposed into convex
    /// parts when not convex) or mjcf:PATH (one body of an MJCF file; its
    /// collision geoms are the parts).
    #[arg(long, default_value = "ball")]
    pub object: String,
    /// Object mass [kg].
    #[arg(long, allow_hyphen_values = true)]
    pub mass: Option<f64>,
    /// Object sliding friction coefficient.
    #[arg(long, allow_hyphen_values = true)]
    pub friction: Option<f64>,
    /// Object pose: x,y,z[,qw,qx,qy,qz] in the world frame [m].
    #[arg(
        long,
        value_delimiter = ',',
        num_args = 1,
        allow_hyphen_values = true,
        value_name = "X,Y,Z[,QW,QX,QY,QZ]"
    )]
    pub pose: Option<Vec<f64>>,
    /// Load this MJCF scene instead of composing ours (its hand is described
    /// by --hand, by default our Allegro's: sites palm, ff_tip, mf_tip, rf_tip,
    /// th_tip, their *_tip_geom geoms and joints ff_j0 … th_j3).
    #[arg(long, value_name = "FILE.xml", conflicts_with_all = ["object", "mass", "friction", "pose"])]
    pub model: Option<PathBuf>,
    /// The hand, and what carries it.
    #[command(flatten)]
    pub robot: RobotArgs,
}

/// The robot: a hand and what carries it.
#[derive(Debug, Args)]
pub struct RobotArgs {
    /// The hand: one of ours (allegro_right, tri3, penta5) or a description file
    /// (TOML, docs/formats.md "Hand description") [default: allegro_right].
    #[arg(long, value_name = "NAME|FILE.toml")]
    pub hand: Option<PathBuf>,
    /// What carries the hand: our Sawyer arm, floating (no arm: the palm
    /// driven in 6 DoF by virtual joints), our 7-DoF fr7 arm, or an arm
    /// description file (TOML, docs/formats.md "Arm description"; docs/hands.md).
    #[arg(
        long,
        default_value = "sawyer",
        value_name = "sawyer|floating|fr7|FILE.toml"
    )]
    pub arm: String,
}

#[derive(Debug, Subcommand)]
pub enum DatasetCommand {
    /// Generate (one shard of) a dataset into a folder; a rerun resumes it.
    Run {
        /// An object spec (see `grasp --help`); repeat for several.
        #[arg(long, required_unless_present = "objects")]
        object: Vec<String>,
        /// A file of object specs, one per line (# comments), or a folder of
        /// .obj/.stl meshes.
        #[arg(long, value_name = "FILE|DIR", conflicts_with = "object")]
        objects: Option<PathBuf>,
        /// Grasps per object.
        #[arg(long)]
        grasps: usize,
        /// Seed: the same seed gives the same rows on any machine, thread and shard count.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The dataset's folder.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Which shard to run, I/N (0-based): units u with u mod N = I.
        #[arg(long, default_value = "0/1", value_name = "I/N")]
        shard: String,
        /// Also write each valid grasp's record into DIR/records/ (for replay and
        /// `export dexgraspbench DIR/records`).
        #[arg(long)]
        records: bool,
        /// Grasps per chunk file (the unit of resumption).
        #[arg(long, default_value_t = dexgrasp::dataset::DEFAULT_CHUNK)]
        chunk: usize,
        /// The hand, and what carries it (a floating hand approaches from all
        /// around: azimuth ±180°).
        #[command(flatten)]
        robot: RobotArgs,
        /// Print the shard's report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Check that every shard is complete and join them into dataset.parquet,
    /// with summary.md and summary.json.
    Merge {
        /// The dataset's folder.
        #[arg(value_name = "DIR")]
        dir: PathBuf,
        /// Also draw success.png (valid rate per object) and grasps.png (a grid
        /// of each object's first valid grasps; needs offscreen OpenGL).
        #[arg(long)]
        plots: bool,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Randomised grasp trials: object position ±2 cm, yaw, mass 0.05–0.5 kg, friction 0.5–1.5.
    Grasp {
        /// The object (see `grasp --help`).
        #[arg(long, default_value = "ball")]
        object: String,
        /// A file of object specs, one per line (# comments; relative mesh:/mjcf:
        /// paths from the file's folder), or a folder of .obj/.stl meshes, run one
        /// after another.
        #[arg(long, value_name = "FILE", conflicts_with = "object")]
        objects: Option<PathBuf>,
        /// Trials per object.
        #[arg(long, default_value_t = 100)]
        trials: usize,
        /// Pick and place each grasp into the container instead of the disturbance test.
        #[arg(long)]
        place: bool,
        /// Approach of the synthesis (see `grasp --help`).
        #[arg(long, default_value = "auto", allow_hyphen_values = true)]
        approach: String,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Write every trial's grasp record here, as {label}_{index}.grasp.json.
        #[arg(long, value_name = "DIR")]
        records: Option<PathBuf>,
        /// Which validation: ours (lift, hold, our disturbance test),
        /// DexGraspBench's disturbance test in its floating-hand scene, or both
        /// on the same grasps.
        #[arg(long, value_enum, default_value = "ours", conflicts_with = "place")]
        protocol: Protocol,
        /// The hand, and what carries it.
        #[command(flatten)]
        robot: RobotArgs,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// A dataset's rate against the physics limit: threads ÷ (mean steps per
    /// grasp × measured step time).
    Dataset {
        /// An object spec; repeat for several.
        #[arg(long, default_values_t = ["ball".to_string(), "cube".to_string()])]
        object: Vec<String>,
        /// Grasps per object.
        #[arg(long, default_value_t = 100)]
        grasps: usize,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The dataset's folder (a fresh one; default: a temporary folder, removed after).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// The hand, and what carries it (see `dataset run --help`).
        #[command(flatten)]
        robot: RobotArgs,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// TRAC-IK's protocol (N random reachable targets per problem, 5 ms budget,
    /// 1e-5 tolerances), and the same targets from the start posture with the
    /// solver's defaults.
    Ik {
        /// Samples per problem.
        #[arg(long, default_value_t = 1000)]
        n: usize,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Budget per solve of TRAC-IK's protocol [ms].
        #[arg(long, default_value_t = 5.0)]
        budget_ms: f64,
        /// Restarts of the solves from the start posture [default: the solver's].
        #[arg(long)]
        restarts: Option<usize>,
        /// Iteration budget of the solves from the start posture [default: the solver's].
        #[arg(long)]
        max_iterations: Option<usize>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Debug, Subcommand)]
pub enum HandCommand {
    /// Draft a hand description for an MJCF hand: the digits, the opposing
    /// digit, the palm axes, an opening pre-shape and the squeeze, each guess
    /// with its reason. Prints the TOML, or writes it with --out.
    Describe {
        /// The hand's MJCF file.
        #[arg(value_name = "HAND.xml")]
        model: PathBuf,
        /// Write the description here (atomically) and print only the guesses.
        #[arg(long, value_name = "FILE.toml")]
        out: Option<PathBuf>,
    },
}

#[derive(Debug, Subcommand)]
pub enum ExportCommand {
    /// DexGraspBench's input: one .npy per grasp, the objects' meshes, our hand
    /// model (floating, root body `palm`), its hand config and manifest.json.
    Dexgraspbench {
        /// Grasp records, or folders whose *.grasp.json files are all taken.
        #[arg(value_name = "RECORD.grasp.json|DIR", required = true)]
        records: Vec<PathBuf>,
        /// Output folder (created if needed).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Print the manifest as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Settings of the synthesis.
#[derive(Debug, Args)]
pub struct SynthesisArgs {
    /// Starting height of the palm above the object centre [m].
    #[arg(long, default_value_t = SynthesisSettings::default().height, allow_hyphen_values = true)]
    pub height: f64,
    /// Shift of the palm target along the fingers [m] (negative: toward the wrist).
    #[arg(long, default_value_t = -0.06, allow_hyphen_values = true)]
    pub palm_offset: f64,
    /// Shift of the palm target across the approach, toward the thumb's side
    /// [m], for approaches from above only (negative: away from the thumb).
    /// [default: the hand description's palm.shift, -0.04 for our Allegro]
    #[arg(long, allow_hyphen_values = true)]
    pub palm_shift: Option<f64>,
    /// Approach: auto (side and top; the nearest palm whose grasp closes wins,
    /// the side on a tie), top (palm down, fingers along +x), side (palm facing
    /// +x, fingers along +y, curling about the vertical), or the palm normal
    /// and the finger direction in the world frame, DX,DY,DZ,FX,FY,FZ. An
    /// approach within 45° of the vertical is also tried turned about it to
    /// pinch the object across its narrowest width; `synthesis.pregrasp`
    /// reports the palm normal and fingers used.
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    pub approach: String,
    /// The seed's method: synthesise with the palm at exactly --height, without
    /// the search over nearer palm distances.
    #[arg(long)]
    pub fixed_height: bool,
    /// Seed (synthesis is deterministic; the seed is recorded).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// How a grasp run reports: validation on or off, files, JSON.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Skip the validation in physics.
    #[arg(long)]
    pub no_validate: bool,
    /// Write the run's files here (grasp: pictures, loss curve, GIF of the lift,
    /// scene, final state; sweep: sweep.md, sweep.json, sweep.png).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}
