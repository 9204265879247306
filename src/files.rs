//! Reading input files with a size limit, and writing output files atomically.
//!
//! Every file dexgrasp reads from a user goes through [`read_capped`] with the limit of its
//! kind ([`MAX_MODEL_BYTES`], [`MAX_MESH_BYTES`], [`MAX_JSON_BYTES`], [`MAX_LIST_BYTES`]), so a
//! device such as `/dev/zero` or a runaway file ends in an error instead of filling memory.
//! Folders are refused; other non-regular files (pipes, devices) are read up to the limit.
//!
//! Every file dexgrasp writes goes through [`write_atomic`] or [`write_atomic_with_path`]: the
//! content is written under a temporary name in the same folder and renamed into place, so an
//! interrupted run leaves either the old file or the new one, never a cut-off one.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Largest MJCF model (`--model`, `mjcf:PATH`) read: 64 MiB.
pub const MAX_MODEL_BYTES: u64 = 64 << 20;
/// Largest mesh (`mesh:PATH`, OBJ or STL) read: 64 MiB.
pub const MAX_MESH_BYTES: u64 = 64 << 20;
/// Largest JSON input (`--targets`, `--qpos`, `--contacts`) read: 16 MiB.
pub const MAX_JSON_BYTES: u64 = 16 << 20;
/// Largest list file (`bench grasp --objects`) read: 1 MiB.
pub const MAX_LIST_BYTES: u64 = 1 << 20;

/// Creates the folder `dir` and its parents ([`std::fs::create_dir_all`]); a
/// path that exists and is not a folder is an error that says so (the standard
/// library's says "File exists").
pub fn create_folder(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| {
        if dir.exists() && !dir.is_dir() {
            std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                "it exists and is not a folder",
            )
        } else {
            e
        }
    })
}

/// Why a file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file holds more than the limit of its kind.
    #[error(
        "{path}: larger than the {limit_mib} MiB allowed for {}",
        article(kind)
    )]
    TooLarge {
        /// The file.
        path: String,
        /// What it was read as, e.g. "JSON file".
        kind: &'static str,
        /// The limit \[MiB\].
        limit_mib: u64,
    },
    /// The path is a folder.
    #[error("{path}: is a folder, not a file")]
    Folder {
        /// The path.
        path: String,
    },
    /// The path is not a regular file where one is needed (a device or a pipe that another
    /// reader, such as MuJoCo, would read without a limit).
    #[error("{path}: is not a regular file")]
    NotRegular {
        /// The path.
        path: String,
    },
    /// The operating system refused.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

impl FileError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }
}

/// `target` as a path relative to the folder `from` (both made absolute
/// first, `..` where they part), for a file that names another by a relative
/// path; `target` as given when either cannot be made absolute.
pub fn relative_path(target: &Path, from: &Path) -> std::path::PathBuf {
    let (Ok(target_abs), Ok(from)) = (std::fs::canonicalize(target), std::fs::canonicalize(from))
    else {
        return target.to_path_buf();
    };
    let (t, f): (Vec<_>, Vec<_>) = (
        target_abs.components().collect(),
        from.components().collect(),
    );
    let common = t.iter().zip(&f).take_while(|(a, b)| a == b).count();
    let mut path = std::path::PathBuf::new();
    for _ in common..f.len() {
        path.push("..");
    }
    for c in &t[common..] {
        path.push(c);
    }
    path
}

/// `n` and the noun that fits it, for messages: "1 body", "2 bodies".
pub fn counted(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// `kind` with its indefinite article: "an arm description", "a mesh".
fn article(kind: &str) -> String {
    match kind.starts_with(['a', 'e', 'i', 'o', 'u']) {
        true => format!("an {kind}"),
        false => format!("a {kind}"),
    }
}

/// The bytes of the file at `path`, at most `limit` of them; `kind` names the file in the
/// error (e.g. "JSON file").
///
/// # Errors
/// [`FileError::Folder`] for a folder, [`FileError::NotRegular`] for a FIFO or a socket
/// (which would block), [`FileError::TooLarge`] when the file holds more than `limit` bytes
/// (only `limit + 1` are ever read), [`FileError::Io`] otherwise.
pub fn read_capped(path: &Path, limit: u64, kind: &'static str) -> Result<Vec<u8>, FileError> {
    use std::os::unix::fs::FileTypeExt;
    // Opening a FIFO or a socket would wait for a writer: refused before it is opened.
    let kind_of = std::fs::metadata(path).map_err(|e| FileError::io(path, e))?;
    if kind_of.file_type().is_fifo() || kind_of.file_type().is_socket() {
        return Err(FileError::NotRegular {
            path: path.display().to_string(),
        });
    }
    let file = std::fs::File::open(path).map_err(|e| FileError::io(path, e))?;
    let meta = file.metadata().map_err(|e| FileError::io(path, e))?;
    if meta.is_dir() {
        return Err(FileError::Folder {
            path: path.display().to_string(),
        });
    }
    let too_large = || FileError::TooLarge {
        path: path.display().to_string(),
        kind,
        limit_mib: limit >> 20,
    };
    if meta.is_file() && meta.len() > limit {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| FileError::io(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(bytes)
}

/// [`read_capped`] as UTF-8 text.
///
/// # Errors
/// As [`read_capped`]; invalid UTF-8 is [`FileError::Io`] of kind `InvalidData`.
pub fn read_text_capped(path: &Path, limit: u64, kind: &'static str) -> Result<String, FileError> {
    let bytes = read_capped(path, limit, kind)?;
    String::from_utf8(bytes).map_err(|e| {
        FileError::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()),
        )
    })
}

/// Checks that `path` is a regular file of at most `limit` bytes, for files that another
/// library (MuJoCo) reads itself.
///
/// # Errors
/// [`FileError::Folder`], [`FileError::NotRegular`], [`FileError::TooLarge`] or
/// [`FileError::Io`].
pub fn check_regular(path: &Path, limit: u64, kind: &'static str) -> Result<(), FileError> {
    let meta = std::fs::metadata(path).map_err(|e| FileError::io(path, e))?;
    let path_text = || path.display().to_string();
    if meta.is_dir() {
        return Err(FileError::Folder { path: path_text() });
    }
    if !meta.is_file() {
        return Err(FileError::NotRegular { path: path_text() });
    }
    if meta.len() > limit {
        return Err(FileError::TooLarge {
            path: path_text(),
            kind,
            limit_mib: limit >> 20,
        });
    }
    Ok(())
}

/// A temporary path beside `path` that keeps its extension (so writers that choose the
/// format by extension, like plotters, still do): `.{stem}.tmp{pid}-{n}.{ext}`.
fn temporary_path(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let stem = path
        .file_stem()
        .map_or_else(|| "out".into(), |s| s.to_string_lossy());
    let name = match path.extension() {
        Some(ext) => format!(
            ".{stem}.tmp{}-{n}.{}",
            std::process::id(),
            ext.to_string_lossy()
        ),
        None => format!(".{stem}.tmp{}-{n}", std::process::id()),
    };
    path.with_file_name(name)
}

/// Writes the file at `path` atomically: `write` fills a temporary file in the same folder,
/// which then replaces `path` by a rename. If `write` fails (or the process dies first),
/// `path` is untouched and the temporary file is removed (or, after a crash, left under its
/// hidden `.…tmp…` name).
///
/// # Errors
/// [`FileError::Io`] when creating, writing or renaming fails; `write`'s own error is
/// passed through as [`FileError::Io`] too.
pub fn write_atomic<F>(path: &Path, write: F) -> Result<(), FileError>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    write_atomic_with_path(path, |tmp| {
        let file = std::fs::File::create(tmp)?;
        let mut out = std::io::BufWriter::new(file);
        write(&mut out)?;
        out.into_inner().map_err(|e| e.into_error())?.sync_all()
    })
}

/// [`write_atomic`] for writers that take a path (plotters, encoders that open the file
/// themselves): `write` writes the temporary path it is given, which then replaces `path`.
///
/// # Errors
/// As [`write_atomic`].
pub fn write_atomic_with_path<F>(path: &Path, write: F) -> Result<(), FileError>
where
    F: FnOnce(&Path) -> std::io::Result<()>,
{
    let tmp = temporary_path(path);
    let result = write(&tmp).and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(FileError::io(path, e));
    }
    Ok(())
}

/// Removes the files of folder `dir` named `{prefix}_…` with one of `extensions`, as a
/// previous run wrote them, so that a rerun does not leave the two runs' files mixed.
/// Returns how many were removed.
///
/// # Errors
/// [`FileError::Io`] when the folder cannot be listed or a file cannot be removed.
pub fn remove_previous(dir: &Path, prefix: &str, extensions: &[&str]) -> Result<usize, FileError> {
    let start = format!("{prefix}_");
    let mut removed = 0;
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(FileError::io(dir, e)),
    };
    for entry in entries {
        let entry = entry.map_err(|e| FileError::io(dir, e))?;
        let path = entry.path();
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let ext_ok = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| extensions.contains(&e));
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if is_file && ext_ok && name.starts_with(&start) {
            std::fs::remove_file(&path).map_err(|e| FileError::io(&path, e))?;
            removed += 1;
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A folder of its own for one test, removed when dropped.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> Self {
            let dir =
                std::env::temp_dir().join(format!("dexgrasp-files-{name}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            Self(dir)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            std::fs::remove_dir_all(&self.0).ok();
        }
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_folder_is_created_and_a_file_in_its_place_named() {
        let dir = TempDir::new("folder");
        create_folder(&dir.0.join("a/b")).unwrap();
        assert!(dir.0.join("a/b").is_dir());
        std::fs::write(dir.0.join("f"), "").unwrap();
        let e = create_folder(&dir.0.join("f")).unwrap_err();
        assert_eq!(e.to_string(), "it exists and is not a folder");
    }

    #[test]
    fn relative_paths_climb_to_the_common_folder() {
        let dir = TempDir::new("relative");
        std::fs::create_dir_all(dir.0.join("model/meshes")).unwrap();
        std::fs::create_dir_all(dir.0.join("descriptions")).unwrap();
        let target = dir.0.join("model/hand.xml");
        std::fs::write(&target, "").unwrap();
        assert_eq!(
            relative_path(&target, &dir.0.join("descriptions")),
            Path::new("../model/hand.xml")
        );
        assert_eq!(
            relative_path(&target, &dir.0.join("model")),
            Path::new("hand.xml")
        );
        let missing = dir.0.join("missing.xml");
        assert_eq!(relative_path(&missing, &dir.0), missing);
    }

    #[test]
    fn an_interrupted_write_leaves_the_old_file_and_no_partial_one() {
        let dir = TempDir::new("atomic");
        let path = dir.0.join("report.md");
        write_atomic(&path, |w| w.write_all(b"old run")).unwrap();
        let failed = write_atomic(&path, |w| {
            w.write_all(b"half of the new")?;
            Err(std::io::Error::other("interrupted"))
        });
        assert!(failed.unwrap_err().to_string().contains("interrupted"));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old run");
        assert_eq!(names(&dir.0), vec!["report.md"]);
        // A writer that takes a path sees a temporary name with the same extension.
        write_atomic_with_path(&path, |tmp| {
            assert_eq!(tmp.extension().unwrap(), "md");
            assert_ne!(tmp, path);
            std::fs::write(tmp, "new run")
        })
        .unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new run");
        assert_eq!(names(&dir.0), vec!["report.md"]);
    }

    #[test]
    fn reads_are_capped() {
        let dir = TempDir::new("capped");
        let path = dir.0.join("a.json");
        std::fs::write(&path, vec![b' '; 2048]).unwrap();
        assert_eq!(read_capped(&path, 2048, "JSON file").unwrap().len(), 2048);
        let e = read_capped(&path, 2047, "JSON file").unwrap_err();
        assert!(matches!(e, FileError::TooLarge { .. }), "{e}");
        let e = read_capped(&dir.0, 10, "JSON file").unwrap_err();
        assert!(matches!(e, FileError::Folder { .. }), "{e}");
        #[cfg(unix)]
        {
            let start = std::time::Instant::now();
            let e = read_capped(Path::new("/dev/zero"), MAX_JSON_BYTES, "JSON file").unwrap_err();
            assert!(e.to_string().contains("larger than the 16 MiB"), "{e}");
            assert!(start.elapsed().as_secs() < 5);
            let e = check_regular(Path::new("/dev/zero"), MAX_MODEL_BYTES, "model").unwrap_err();
            assert!(matches!(e, FileError::NotRegular { .. }), "{e}");
            // A FIFO with no writer: refused, not waited on.
            let dir = TempDir::new("fifo");
            let fifo = dir.0.join("model.xml");
            let made = std::process::Command::new("mkfifo")
                .arg(&fifo)
                .status()
                .unwrap();
            assert!(made.success());
            let e = read_capped(&fifo, MAX_MODEL_BYTES, "model").unwrap_err();
            assert!(matches!(e, FileError::NotRegular { .. }), "{e}");
        }
    }

    #[test]
    fn previous_files_of_a_label_are_removed() {
        let dir = TempDir::new("previous");
        for name in [
            "ball_scene.xml",
            "ball_lift.gif",
            "ball_grasp_front.png",
            "ball_notes.txt",
            "balloon_scene.xml",
            "cube_scene.xml",
        ] {
            std::fs::write(dir.0.join(name), "x").unwrap();
        }
        let removed = remove_previous(&dir.0, "ball", &["xml", "png", "gif", "json"]).unwrap();
        assert_eq!(removed, 3);
        assert_eq!(
            names(&dir.0),
            vec!["ball_notes.txt", "balloon_scene.xml", "cube_scene.xml"]
        );
    }
}
