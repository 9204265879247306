//! Datasets: the same rows on any shard and thread count; a killed shard
//! resumes with no duplicate and no missing row; bad requests are refused
//! without touching what a folder holds; pandas, polars and pyarrow read it.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use common::assert_one_line_error;
use dexgrasp::dataset::{DatasetSpec, Shard, merge, read_parquet, run_shard, same_rows, schema};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dexgrasp-dataset-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn dexgrasp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dexgrasp"))
        .args(args)
        .output()
        .unwrap()
}

fn spec(shards: usize) -> DatasetSpec {
    DatasetSpec {
        shards,
        chunk: 2,
        ..DatasetSpec::new(vec!["ball".into(), "cube".into()], 5, 11)
    }
}

/// Runs every shard of `spec` into `dir` on a pool of `threads`, then merges.
fn generate(spec: &DatasetSpec, dir: &Path, threads: usize) -> arrow_array::RecordBatch {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    for index in (0..spec.shards).rev() {
        let shard = Shard {
            index,
            count: spec.shards,
        };
        pool.install(|| run_shard(spec, dir, shard, &|_| {}))
            .unwrap();
    }
    let report = merge(dir).unwrap();
    assert_eq!(report.rows, spec.units());
    read_parquet(&dir.join("dataset.parquet"), &schema()).unwrap()
}

#[test]
fn any_shard_and_thread_count_gives_the_same_rows() {
    let one = generate(&spec(1), &temp_dir("one"), 2);
    let three = generate(&spec(3), &temp_dir("three"), 1);
    assert_eq!(one.num_rows(), 10);
    assert!(
        same_rows(&one, &three),
        "3 shards on 1 thread differ from 1 shard on 2"
    );
    let other_seed = generate(
        &DatasetSpec {
            seed: 12,
            ..spec(1)
        },
        &temp_dir("seed12"),
        2,
    );
    assert!(
        !same_rows(&one, &other_seed),
        "another seed draws other grasps"
    );
}

/// A floating hand's dataset: the same rows on any shard and thread count,
/// approaches from all around (some from the robot's side of the object, which
/// the Sawyer's ±60° never draws), the manifest naming the arm and the hand.
#[test]
fn a_floating_hands_dataset_is_the_same_on_any_shard_count() {
    use dexgrasp::scene::{Arm, Robot};
    let robot = Robot {
        arm: Arm::Floating,
        ..Robot::allegro().unwrap()
    };
    let floating = |shards| DatasetSpec {
        shards,
        chunk: 2,
        ..DatasetSpec::new(vec!["ball".into()], 6, 3).with_robot(&robot)
    };
    let (dir_one, dir_two) = (temp_dir("float-one"), temp_dir("float-two"));
    let one = generate(&floating(1), &dir_one, 2);
    let two = generate(&floating(2), &dir_two, 1);
    assert!(
        same_rows(&one, &two),
        "2 shards on 1 thread differ from 1 on 2"
    );
    let manifest = dexgrasp::dataset::Manifest::read(&dir_one).unwrap();
    assert_eq!(manifest.spec.arm, Arm::Floating);
    assert_eq!(manifest.joints.arm[0], "float_x");
    assert_eq!(manifest.spec.draw.azimuth_deg, 180.0);
    assert_eq!(manifest.spec.robot().unwrap(), robot);
    // The same dataset on the Sawyer is another dataset: refused, naming why.
    let on_the_arm = DatasetSpec {
        arm: Arm::Sawyer,
        ..floating(1)
    };
    let e = run_shard(&on_the_arm, &dir_one, Shard { index: 0, count: 1 }, &|_| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("its hand is carried by `floating`, not `sawyer`"),
        "{e}"
    );
}

/// Chunk files written so far in `dir`'s only shard.
fn chunks(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("shards/0-of-1"))
        .map(|d| {
            d.filter(|e| {
                let name = e.as_ref().unwrap().file_name();
                let name = name.to_string_lossy();
                name.starts_with("chunk-") && name.ends_with(".parquet")
            })
            .count()
        })
        .unwrap_or(0)
}

#[test]
fn a_killed_shard_resumes_with_no_duplicate_and_no_missing_row() {
    let dir = temp_dir("killed");
    let out = dir.join("d");
    let args = [
        "dataset", "run", "--object", "ball", "--object", "cube", "--grasps", "5", "--seed", "11",
        "--chunk", "2", "--out",
    ];
    let mut child = Command::new(env!("CARGO_BIN_EXE_dexgrasp"))
        .args(args)
        .arg(&out)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while chunks(&out) < 2 && started.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = chunks(&out);
    assert!(
        (2..5).contains(&before),
        "killed after {before} of 5 chunks"
    );

    let resumed = dexgrasp(&[&args[..], &[out.to_str().unwrap(), "--json"]].concat());
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&resumed.stdout).unwrap();
    assert_eq!(report["chunks_resumed"], before as u64);
    assert_eq!(report["grasps_run"], (10 - 2 * before) as u64);
    assert!(
        dexgrasp(&["dataset", "merge", out.to_str().unwrap()])
            .status
            .success()
    );
    let killed = read_parquet(&out.join("dataset.parquet"), &schema()).unwrap();
    let whole = generate(&spec(1), &dir.join("whole"), 2);
    assert!(
        same_rows(&killed, &whole),
        "the resumed dataset is the uninterrupted one"
    );
}

#[test]
fn bad_requests_are_refused_and_nothing_written_is_lost() {
    let dir = temp_dir("bad");
    let out = dir.join("d");
    let o = out.to_str().unwrap();
    let run = |extra: &[&str]| {
        dexgrasp(
            &[
                &[
                    "dataset", "run", "--object", "ball", "--grasps", "2", "--out", o,
                ],
                extra,
            ]
            .concat(),
        )
    };
    for (shard, needle) in [
        ("3/2", "I must be in [0, 1]"),
        ("0/0", "N must be in"),
        ("x", "expected I/N"),
    ] {
        assert_one_line_error(&run(&["--shard", shard]), needle);
    }
    assert_one_line_error(
        &dexgrasp(&[
            "dataset", "run", "--object", "teapot", "--grasps", "2", "--out", o,
        ]),
        "unknown object `teapot`",
    );
    assert!(run(&["--seed", "1"]).status.success());
    let files = |p: &Path| {
        let mut v: Vec<_> = walk(p);
        v.sort();
        v
    };
    let written = files(&out);
    assert_one_line_error(&run(&["--seed", "2"]), "its seed is 1, not 2");
    assert_one_line_error(
        &run(&["--seed", "1", "--shard", "0/2"]),
        "split into 1 shard, not 2",
    );
    assert_eq!(files(&out), written, "a refused run touches nothing");

    std::fs::remove_file(out.join("shards/0-of-1/chunk-000000.parquet")).unwrap();
    assert_one_line_error(
        &dexgrasp(&["dataset", "merge", o]),
        "chunks is missing (shard 0/1 chunk 0)",
    );
    // A chunk of another dataset in its place, or a broken file: named, on resume and on merge.
    let other = dir.join("other");
    let chunk = "shards/0-of-1/chunk-000000.parquet";
    assert!(
        dexgrasp(&[
            "dataset",
            "run",
            "--object",
            "ball",
            "--grasps",
            "2",
            "--seed",
            "2",
            "--out",
            other.to_str().unwrap(),
        ])
        .status
        .success()
    );
    std::fs::copy(other.join(chunk), out.join(chunk)).unwrap();
    let foreign = "a chunk of another dataset: its seed is 2, not 1";
    assert_one_line_error(&dexgrasp(&["dataset", "merge", o]), foreign);
    assert_one_line_error(&run(&["--seed", "1"]), foreign);
    std::fs::write(out.join(chunk), b"PAR1 cut short").unwrap();
    assert_one_line_error(&run(&["--seed", "1"]), "not a readable chunk");
    std::fs::remove_file(out.join(chunk)).unwrap();
    assert_one_line_error(
        &dexgrasp(&["dataset", "merge", dir.to_str().unwrap()]),
        "not a dataset folder",
    );
}

fn walk(dir: &Path) -> Vec<(PathBuf, u64)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(walk(&path));
        } else {
            let len = std::fs::metadata(&path).unwrap().len();
            out.push((path, len));
        }
    }
    out
}

#[test]
fn pandas_polars_and_pyarrow_read_the_dataset_and_merge_draws_it() {
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    assert!(
        python.exists(),
        "{} is missing: run `bash scripts/setup.sh`",
        python.display()
    );
    let dir = temp_dir("readers");
    generate(&spec(1), &dir, 2);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/read_dataset.py");
    let out = Command::new(python)
        .arg(script)
        .arg(dir.join("dataset.parquet"))
        .arg("10")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let plots = dexgrasp(&["dataset", "merge", dir.to_str().unwrap(), "--plots"]);
    assert!(
        plots.status.success(),
        "{}",
        String::from_utf8_lossy(&plots.stderr)
    );
    for (file, width) in [("success.png", 160 + 90 * 2), ("grasps.png", 4 * 240)] {
        let bytes = std::fs::read(dir.join(file)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{file}");
        let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
        assert_eq!(w, width, "{file}'s width");
    }
}

/// With `--records`, every valid grasp's record lands in DIR/records; each
/// replays to its row's verdict, and the folder exports for DexGraspBench.
#[test]
fn a_datasets_records_replay_and_export() {
    let dir = temp_dir("records");
    let out = dir.join("d");
    let o = out.to_str().unwrap();
    let run = dexgrasp(&[
        "dataset",
        "run",
        "--object",
        "ball",
        "--grasps",
        "3",
        "--seed",
        "4",
        "--out",
        o,
        "--records",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(dexgrasp(&["dataset", "merge", o]).status.success());
    let rows = read_parquet(&out.join("dataset.parquet"), &schema()).unwrap();
    let valid = arrow_array::cast::AsArray::as_boolean(rows.column_by_name("success").unwrap())
        .true_count();
    let records: Vec<PathBuf> = std::fs::read_dir(out.join("records"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(records.len(), valid, "one record per valid row");
    assert!(valid > 0);
    let replayed = dexgrasp(&["replay", records[0].to_str().unwrap()]);
    assert!(
        replayed.status.success(),
        "{}",
        String::from_utf8_lossy(&replayed.stderr)
    );
    assert!(String::from_utf8_lossy(&replayed.stdout).contains("every number identical"));
    let export = dir.join("dgb");
    let exported = dexgrasp(&[
        "export",
        "dexgraspbench",
        out.join("records").to_str().unwrap(),
        "--out",
        export.to_str().unwrap(),
    ]);
    assert!(
        exported.status.success(),
        "{}",
        String::from_utf8_lossy(&exported.stderr)
    );
    let npy = std::fs::read_dir(&export)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "npy")
        })
        .count();
    assert_eq!(npy, valid);
}
