//! A real single-node Slurm cluster on this machine (`scripts/slurm/cluster.sh`) runs job
//! arrays submitted by `scripts/slurm/submit.sh`: the array of shards, then the merge.
//!
//! Needs root and Debian's `slurm-wlm` and `munge` (`scripts/setup.sh` installs them), as CI
//! has. Each test starts its own cluster in a temporary folder, one test at a time, and a
//! guard stops it (every daemon by its recorded pid) however the test ends. Every wait is
//! bounded, so a daemon that does not come up fails the test with its log, never hangs it.

use dexgrasp::dataset::TIMING_COLUMNS;
use std::fs::File;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// One cluster at a time: both would share the machine's two cores.
static ONE_CLUSTER: Mutex<()> = Mutex::new(());

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scripts/slurm")
        .join(name)
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dexgrasp-slurm-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The end of a bounded run: whether it exited 0, its exit code, and its stdout and stderr.
struct Run {
    ok: bool,
    code: Option<i32>,
    output: String,
}

/// Runs `cmd` with stdout and stderr into `log`, for at most `limit`; on time-out kills it and
/// panics with what it printed.
fn run(cmd: &mut Command, limit: Duration, log: &Path) -> Run {
    let file = File::create(log).unwrap();
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(file.try_clone().unwrap())
        .stderr(file)
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            let output = std::fs::read_to_string(log).unwrap_or_default();
            panic!("{cmd:?} did not end within {limit:?}; it printed:\n{output}");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    Run {
        ok: status.success(),
        code: status.code(),
        output: std::fs::read_to_string(log).unwrap_or_default(),
    }
}

/// A running cluster; dropping it runs `cluster.sh stop`, which cancels the jobs and stops
/// exactly the daemons `start` recorded.
struct Cluster {
    state: PathBuf,
}

impl Cluster {
    fn start(name: &str) -> Cluster {
        // SAFETY: geteuid has no preconditions and cannot fail.
        let root = unsafe { libc::geteuid() } == 0;
        assert!(
            root,
            "tests/slurm.rs starts slurmd and munged, which needs root (CI runs as root)"
        );
        // The guard exists before `start`, so that a half-started cluster is stopped too.
        let cluster = Cluster {
            state: temp_dir(&format!("{name}-cluster")),
        };
        let started = Instant::now();
        let run = run(
            Command::new("bash")
                .arg(script("cluster.sh"))
                .arg("start")
                .arg(&cluster.state)
                .env("START_TIMEOUT", "30")
                // Should this process be killed before the guard runs, a watchdog stops the
                // cluster within a second.
                .env("WATCH_PID", std::process::id().to_string()),
            Duration::from_secs(120),
            &cluster.state.join("start.log"),
        );
        assert!(run.ok, "cluster.sh start failed:\n{}", run.output);
        eprintln!("slurm: cluster up in {:.1?}", started.elapsed());
        cluster
    }

    /// `program` with SLURM_CONF pointing at this cluster, and no other `SLURM_*` or
    /// `SBATCH_*` variable (as inside a job on another cluster) to change what sbatch does.
    fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut cmd = Command::new(program);
        for (name, _) in std::env::vars_os() {
            let name = name.to_string_lossy();
            if name.starts_with("SLURM_") || name.starts_with("SBATCH_") {
                cmd.env_remove(&*name);
            }
        }
        cmd.env("SLURM_CONF", self.state.join("slurm.conf"));
        cmd
    }

    /// `submit.sh args… --wait --timeout 300`, bounded.
    fn submit(&self, args: &[&str], log: &Path) -> Run {
        let mut cmd = self.command("bash");
        cmd.arg(script("submit.sh"))
            .args(args)
            .args(["--wait", "--timeout", "300"]);
        run(&mut cmd, Duration::from_secs(330), log)
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let log = self.state.join("stop.log");
        let run = run(
            Command::new("bash")
                .arg(script("cluster.sh"))
                .arg("stop")
                .arg(&self.state),
            Duration::from_secs(120),
            &log,
        );
        if run.ok {
            let _ = std::fs::remove_dir_all(&self.state);
        } else if std::thread::panicking() {
            eprintln!("cluster.sh stop failed:\n{}", run.output);
        } else {
            panic!("cluster.sh stop failed:\n{}", run.output);
        }
    }
}

/// A stand-in for `dexgrasp dataset run|merge`: shard I of N writes the (object, grasp)
/// pairs k with k mod N = I; merge sorts them all into one file. A file `fail-I` in the output
/// folder makes shard I fail.
const STAND_IN: &str = r#"#!/usr/bin/env bash
set -euo pipefail
[ "$1" = dataset ]
case "$2" in
  run)
    shift 2
    while [ $# -gt 0 ]; do
      case "$1" in --objects) o=$2 ;; --grasps) g=$2 ;; --seed) s=$2 ;; --out) d=$2 ;; --shard) sh=$2 ;; esac
      shift 2
    done
    i=${sh%/*} n=${sh#*/} k=0
    [ ! -e "$d/fail-$i" ] || { echo "shard $i fails on purpose" >&2; exit 3; }
    grep -v '^#' "$o" | while read -r obj; do
      [ -n "$obj" ] || continue
      for ((j = 0; j < g; j++)); do
        [ $((k % n)) -ne "$i" ] || echo "$obj $j seed=$s shard=$i host=$(hostname)"
        k=$((k + 1))
      done
    done >"$d/shard-$i.tmp"
    mv "$d/shard-$i.tmp" "$d/shard-$i.txt" ;;
  merge) sort "$3"/shard-*.txt >"$3/dataset.txt" ;;
esac
"#;

/// The cluster layer on its own: a four-task array whose shard 2 fails leaves the merge
/// cancelled and `submit.sh --wait` names the shard; resubmitting that shard alone
/// (`--tasks 2`) completes the dataset.
#[test]
fn cluster_runs_an_array_job() {
    let _one = ONE_CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("array");
    let cluster = Cluster::start("array");

    let bin = dir.join("dexgrasp-stand-in");
    std::fs::write(&bin, STAND_IN).unwrap();
    std::fs::set_permissions(&bin, std::fs::Permissions::from_mode(0o755)).unwrap();
    let objects = dir.join("objects.txt");
    std::fs::write(&objects, "# two objects\nball\ncube\n").unwrap();
    let out = dir.join("dataset");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("fail-2"), "").unwrap();
    let (bin, objects, out_s) = (
        bin.to_str().unwrap(),
        objects.to_str().unwrap(),
        out.to_str().unwrap(),
    );
    let args = [
        "--bin",
        bin,
        "--objects",
        objects,
        "--grasps",
        "4",
        "--seed",
        "7",
        "--out",
        out_s,
        "--shards",
        "4",
    ];

    let started = Instant::now();
    let first = cluster.submit(&args, &dir.join("submit-1.log"));
    eprintln!(
        "slurm: array with a failing shard in {:.1?}",
        started.elapsed()
    );
    assert_eq!(first.code, Some(1), "{}", first.output);
    assert!(
        first.output.contains("merge job")
            && first.output.contains("CANCELLED")
            && first.output.contains("shards not completed: 2 (FAILED"),
        "{}",
        first.output
    );
    assert!(!out.join("dataset.txt").exists());
    for i in [0, 1, 3] {
        assert!(out.join(format!("shard-{i}.txt")).exists(), "shard {i}");
    }

    std::fs::remove_file(out.join("fail-2")).unwrap();
    let second = cluster.submit(
        &[&args[..], &["--tasks", "2"]].concat(),
        &dir.join("submit-2.log"),
    );
    assert!(second.ok, "{}", second.output);
    assert!(second.output.contains("array_job=") && second.output.contains("merge_job="));

    let host =
        String::from_utf8(Command::new("hostname").arg("-s").output().unwrap().stdout).unwrap();
    let merged = std::fs::read_to_string(out.join("dataset.txt")).unwrap();
    let expected: Vec<String> = ["ball", "cube"]
        .iter()
        .flat_map(|obj| (0..4).map(move |j| (obj, j)))
        .enumerate()
        .map(|(k, (obj, j))| format!("{obj} {j} seed=7 shard={} host={}", k % 4, host.trim()))
        .collect();
    assert_eq!(merged.lines().collect::<Vec<_>>(), expected);
    // Each task that ran left its log in DIR/slurm; the cancelled merge never ran.
    let logs: Vec<_> = std::fs::read_dir(out.join("slurm"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(
        logs.iter().filter(|l| l.starts_with("dataset-")).count(),
        5,
        "{logs:?}"
    );
    assert_eq!(
        logs.iter().filter(|l| l.starts_with("merge-")).count(),
        1,
        "{logs:?}"
    );
    drop(cluster);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The rows of a Parquet file, each as `column=value` strings, the wall-clock
/// columns ([`TIMING_COLUMNS`]) left out.
fn parquet_rows(path: &Path) -> Vec<Vec<String>> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let file = File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let reader =
        SerializedFileReader::new(file).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    reader
        .get_row_iter(None)
        .unwrap()
        .map(|row| {
            row.unwrap()
                .get_column_iter()
                .filter(|(name, _)| !TIMING_COLUMNS.contains(&name.as_str()))
                .map(|(name, value)| format!("{name}={value}"))
                .collect()
        })
        .collect()
}

/// `dexgrasp args…`, which must succeed within ten minutes.
fn dexgrasp(args: &[&str], log: &Path) {
    let run = run(
        Command::new(env!("CARGO_BIN_EXE_dexgrasp")).args(args),
        Duration::from_secs(600),
        log,
    );
    assert!(run.ok, "dexgrasp {}: {}", args.join(" "), run.output);
}

/// `ball` and `cube`, 4 grasps each, as 4 shards on the cluster (the array, then the merge
/// after it), give the same Parquet rows as one process (`--shard 0/1`) with the same seed.
#[test]
fn dataset_on_slurm_equals_one_process() {
    let _one = ONE_CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("dataset");
    let objects = dir.join("objects.txt");
    std::fs::write(&objects, "# the test's objects\nball\ncube\n").unwrap();
    let objects = objects.to_str().unwrap();
    let single = dir.join("single");
    let single_s = single.to_str().unwrap();

    let started = Instant::now();
    let common = ["--objects", objects, "--grasps", "4", "--seed", "0"];
    dexgrasp(
        &[&["dataset", "run"], &common[..], &["--out", single_s]].concat(),
        &dir.join("single-run.log"),
    );
    dexgrasp(
        &["dataset", "merge", single_s],
        &dir.join("single-merge.log"),
    );
    eprintln!("slurm: one process in {:.1?}", started.elapsed());

    let cluster = Cluster::start("dataset");
    let sharded = dir.join("sharded");
    let sharded_s = sharded.to_str().unwrap();
    let args = [
        &["--bin", env!("CARGO_BIN_EXE_dexgrasp")],
        &common[..],
        &["--out", sharded_s, "--shards", "4"],
    ]
    .concat();
    let started = Instant::now();
    let submitted = cluster.submit(&args, &dir.join("submit.log"));
    assert!(submitted.ok, "{}", submitted.output);
    eprintln!("slurm: 4 shards and the merge in {:.1?}", started.elapsed());

    let one = parquet_rows(&single.join("dataset.parquet"));
    let four = parquet_rows(&sharded.join("dataset.parquet"));
    assert_eq!(one.len(), 8, "2 objects × 4 grasps");
    assert_eq!(
        four.len(),
        one.len(),
        "rows on the cluster and in one process"
    );
    for (i, (a, b)) in one.iter().zip(&four).enumerate() {
        assert_eq!(a, b, "row {i}: one process, then the cluster");
    }

    // A shard resubmitted after it finished (as after a lost node) changes nothing.
    let again = cluster.submit(
        &[&args[..], &["--tasks", "1"]].concat(),
        &dir.join("submit-again.log"),
    );
    assert!(again.ok, "{}", again.output);
    assert_eq!(parquet_rows(&sharded.join("dataset.parquet")), four);
    drop(cluster);
    let _ = std::fs::remove_dir_all(&dir);
}
