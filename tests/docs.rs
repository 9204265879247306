//! The documentation is checked against the real program.
//!
//! For every Markdown file (README.md, CHANGELOG.md, docs/*.md):
//!
//! - every fenced `json` block parses;
//! - a fenced block whose info string names a file (```` ```json targets.json ````,
//!   ```` ```text objects.txt ````) is written under that name into the folder the
//!   commands run in, so the commands that use it run on exactly what the docs show;
//! - every `dexgrasp …` line of a shell block (and `cargo run --release -- …`)
//!   runs for real, in document order, in a fresh folder (with `assets/` linked in),
//!   and must succeed. Sizes are capped so the test stays quick (`--trials` at 1,
//!   `--n` at 10, `--grasps` at 2); `demo`, which `tests/cli.rs` runs in full, is only checked to be
//!   accepted. With `--json`, its output must parse, and every top-level field
//!   must be named in docs/formats.md;
//! - every `dexgrasp …` in inline code is accepted by the parser (`--help`
//!   appended: an unknown subcommand or flag, or a value of the wrong type, fails);
//! - every `cargo run --release --example NAME` names a file in examples/.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// A fenced code block: its language, the file it names (if any), the line it
/// starts on and its text.
struct Block {
    lang: String,
    name: Option<String>,
    line: usize,
    text: String,
}

/// One Markdown file, split into its fenced blocks and its prose lines.
struct Doc {
    path: String,
    blocks: Vec<Block>,
    prose: Vec<(usize, String)>,
}

fn read_doc(relative: &str) -> Doc {
    let text = std::fs::read_to_string(Path::new(ROOT).join(relative))
        .unwrap_or_else(|e| panic!("{relative}: {e}"));
    let mut doc = Doc {
        path: relative.to_string(),
        blocks: Vec::new(),
        prose: Vec::new(),
    };
    let mut open: Option<Block> = None;
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if let Some(info) = trimmed.strip_prefix("```") {
            match open.take() {
                Some(block) => doc.blocks.push(block),
                None => {
                    let mut words = info.split_whitespace();
                    open = Some(Block {
                        lang: words.next().unwrap_or("").to_string(),
                        name: words.next().map(str::to_string),
                        line: i + 1,
                        text: String::new(),
                    });
                }
            }
            continue;
        }
        match &mut open {
            Some(block) => {
                block.text += line;
                block.text += "\n";
            }
            None => doc.prose.push((i + 1, line.to_string())),
        }
    }
    assert!(open.is_none(), "{relative}: a code block is never closed");
    doc
}

/// README.md, CHANGELOG.md and every file in docs/.
fn docs() -> Vec<Doc> {
    let mut paths = vec!["README.md".to_string(), "CHANGELOG.md".to_string()];
    let mut more: Vec<String> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .expect("docs/ exists")
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    more.sort();
    paths.extend(more);
    paths.iter().map(|p| read_doc(p)).collect()
}

/// The blocks that name a file, from every document, by name (each name once).
fn named_files(docs: &[Doc]) -> BTreeMap<String, String> {
    let mut files = BTreeMap::new();
    for doc in docs {
        for b in &doc.blocks {
            if let Some(name) = &b.name {
                let old = files.insert(name.clone(), b.text.clone());
                assert!(
                    old.is_none(),
                    "{}:{}: a second block named {name}",
                    doc.path,
                    b.line
                );
            }
        }
    }
    files
}

/// The arguments of a shell line that runs dexgrasp, without the program.
fn dexgrasp_args(line: &str) -> Option<Vec<String>> {
    let line = line.trim().trim_start_matches("$ ");
    let line = line.split(" #").next().unwrap_or(line).trim();
    let rest = line
        .strip_prefix("dexgrasp ")
        .or_else(|| line.split_once("cargo run --release -- ").map(|(_, r)| r))?;
    assert!(
        !rest.contains(['"', '\'', '[', ']', '|', '>', '<']),
        "documented commands are plain words (no quotes, brackets or pipes): {line}"
    );
    Some(rest.split_whitespace().map(str::to_string).collect())
}

fn dexgrasp(args: &[String], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dexgrasp"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// Whether the command line parses: `--help` appended, clap rejects unknown
/// subcommands and flags and mistyped values before it prints the help.
fn accepted(args: &[String]) -> Result<(), String> {
    let mut with_help = args.to_vec();
    with_help.push("--help".into());
    let out = dexgrasp(&with_help, Path::new(ROOT));
    let stdout = String::from_utf8_lossy(&out.stdout);
    if out.status.success() && stdout.contains("Usage:") {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).into_owned())
    }
}

/// The command as the test runs it: sizes capped.
fn capped(args: &[String]) -> Vec<String> {
    let mut out = args.to_vec();
    for i in 1..out.len() {
        let cap = match out[i - 1].as_str() {
            "--trials" => 1,
            "--n" => 10,
            "--grasps" => 2,
            _ => continue,
        };
        if let Ok(v) = out[i].parse::<usize>() {
            out[i] = v.min(cap).to_string();
        }
    }
    out
}

fn fresh_dir(doc: &str) -> PathBuf {
    let name = doc.replace(['/', '.'], "_");
    let dir = std::env::temp_dir().join(format!("dexgrasp-docs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::os::unix::fs::symlink(Path::new(ROOT).join("assets"), dir.join("assets")).unwrap();
    // The third-party meshes and hand the set-up extracted (objects.md's and
    // hands.md's examples), and our test hand files that use them.
    for linked in [".test-assets", "tests"] {
        std::os::unix::fs::symlink(Path::new(ROOT).join(linked), dir.join(linked)).unwrap();
    }
    dir
}

/// The fields docs/formats.md names in backticks.
fn documented_fields() -> String {
    std::fs::read_to_string(Path::new(ROOT).join("docs/formats.md")).unwrap()
}

/// Fails unless every top-level field of `value` (of its first element, for a
/// list) is named in docs/formats.md.
fn check_fields(value: &serde_json::Value, formats: &str, command: &str) {
    let object = match value {
        serde_json::Value::Array(items) => items.first(),
        other => Some(other),
    };
    let Some(serde_json::Value::Object(map)) = object else {
        return;
    };
    let missing: Vec<&String> = map
        .keys()
        .filter(|k| !formats.contains(&format!("`{k}`")))
        .collect();
    assert!(
        missing.is_empty(),
        "`dexgrasp {command}` prints fields docs/formats.md does not name: {missing:?}"
    );
}

/// Runs every command of `doc` in document order in a fresh folder.
fn run_commands_of(relative: &str) {
    let all = docs();
    let files = named_files(&all);
    let doc = all.iter().find(|d| d.path == relative).unwrap();
    let dir = fresh_dir(relative);
    for (name, text) in &files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let formats = documented_fields();
    let mut ran = 0;
    for block in doc
        .blocks
        .iter()
        .filter(|b| matches!(b.lang.as_str(), "sh" | "bash" | "console"))
    {
        for (k, line) in block.text.lines().enumerate() {
            let Some(args) = dexgrasp_args(line) else {
                continue;
            };
            let at = format!(
                "{relative}:{}: dexgrasp {}",
                block.line + 1 + k,
                args.join(" ")
            );
            if args.first().map(String::as_str) == Some("demo") {
                accepted(&args).unwrap_or_else(|e| panic!("{at}: not accepted: {e}"));
                continue;
            }
            let args = capped(&args);
            let out = dexgrasp(&args, &dir);
            assert!(
                out.status.success(),
                "{at}: failed: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            if args.iter().any(|a| a == "--json") {
                let value: serde_json::Value = serde_json::from_slice(&out.stdout)
                    .unwrap_or_else(|e| panic!("{at}: output is not JSON: {e}"));
                check_fields(&value, &formats, &args.join(" "));
            }
            ran += 1;
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!("{relative}: {ran} commands ran");
}

#[test]
fn readme_commands_run() {
    run_commands_of("README.md");
}

#[test]
fn formats_commands_run() {
    run_commands_of("docs/formats.md");
}

#[test]
fn hands_commands_run() {
    run_commands_of("docs/hands.md");
}

#[test]
fn objects_commands_run() {
    run_commands_of("docs/objects.md");
}

#[test]
fn benchmarks_commands_run() {
    run_commands_of("docs/benchmarks.md");
}

#[test]
fn method_and_changelog_commands_run() {
    run_commands_of("docs/method.md");
    run_commands_of("CHANGELOG.md");
}

#[test]
fn json_blocks_parse() {
    for doc in docs() {
        for b in doc.blocks.iter().filter(|b| b.lang == "json") {
            if let Err(e) = serde_json::from_str::<serde_json::Value>(&b.text) {
                panic!("{}:{}: JSON block does not parse: {e}", doc.path, b.line);
            }
        }
    }
}

#[test]
fn inline_commands_are_accepted() {
    let mut checked = 0;
    for doc in docs() {
        for (line_no, line) in &doc.prose {
            // Inline code spans: the text between pairs of backticks.
            for (i, span) in line.split('`').enumerate() {
                if i % 2 == 0 {
                    continue;
                }
                let Some(args) = span.strip_prefix("dexgrasp ") else {
                    continue;
                };
                let args: Vec<String> = args.split_whitespace().map(str::to_string).collect();
                if let Err(e) = accepted(&args) {
                    panic!("{}:{line_no}: `{span}` is not accepted: {e}", doc.path);
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 0, "no inline commands found");
}

#[test]
fn documented_examples_exist() {
    for doc in docs() {
        for b in &doc.blocks {
            for line in b.text.lines() {
                if let Some((_, rest)) = line.split_once("cargo run --release --example ") {
                    let name = rest.split_whitespace().next().unwrap_or("");
                    let path = Path::new(ROOT).join("examples").join(format!("{name}.rs"));
                    assert!(path.exists(), "{}:{}: no example {name}", doc.path, b.line);
                }
            }
        }
    }
}

/// The checks catch what they are for: a flag or a subcommand that does not
/// exist, a value of the wrong type, and a field formats.md does not name.
#[test]
fn the_checks_reject_what_does_not_exist() {
    let words = |s: &str| s.split_whitespace().map(str::to_string).collect::<Vec<_>>();
    assert!(accepted(&words("grasp --object ball --json")).is_ok());
    assert!(accepted(&words("grasp --no-such-flag")).is_err());
    assert!(accepted(&words("no-such-command")).is_err());
    assert!(accepted(&words("bench grasp --trials many")).is_err());
    assert_eq!(
        capped(&words("bench grasp --trials 100")),
        words("bench grasp --trials 1")
    );
    let undocumented = serde_json::json!({"no_such_field_anywhere": 1});
    let caught = std::panic::catch_unwind(|| check_fields(&undocumented, "`q_plus`", "x"));
    assert!(caught.is_err());
}
