//! MJCF files that MuJoCo reads itself, checked before it does: the file and
//! every file its `<include>`s name are regular files within the size limit.

use std::path::{Path, PathBuf};

use super::SceneError;
use crate::files::{FileError, MAX_MODEL_BYTES, read_text_capped};

/// Most `<include>`d files followed from one model file.
pub const MAX_INCLUDES: usize = 256;

/// Checks the MJCF file at `path` before MuJoCo reads it: it and every file its
/// `<include file="…">`s name (taken from the including file's folder, followed
/// recursively, at most [`MAX_INCLUDES`]) are regular files (no devices or
/// FIFOs: MuJoCo reads them without a limit), at most
/// [`MAX_MODEL_BYTES`] together. Returns the path made absolute, so that MuJoCo
/// resolves the file's relative paths (includes, `meshdir`, assets) from its
/// own folder. `kind` names the file in errors.
pub(crate) fn checked_model_file(path: &Path, kind: &'static str) -> Result<PathBuf, SceneError> {
    let absolute = std::fs::canonicalize(path).map_err(|e| FileError::io(path, e))?;
    let mut pending = vec![absolute.clone()];
    let (mut seen, mut total) = (Vec::new(), 0u64);
    while let Some(file) = pending.pop() {
        if seen.contains(&file) {
            continue;
        }
        if seen.len() > MAX_INCLUDES {
            return Err(SceneError::Model(format!(
                "{}: more than {MAX_INCLUDES} included files",
                path.display()
            )));
        }
        crate::files::check_regular(&file, MAX_MODEL_BYTES, kind)?;
        let text = read_text_capped(&file, MAX_MODEL_BYTES, kind)?;
        total += text.len() as u64;
        if total > MAX_MODEL_BYTES {
            return Err(FileError::TooLarge {
                path: path.display().to_string(),
                kind,
                limit_mib: MAX_MODEL_BYTES >> 20,
            }
            .into());
        }
        let folder = file.parent().unwrap_or(Path::new("/")).to_path_buf();
        for name in included_files(&text) {
            let included = folder.join(name);
            let included = std::fs::canonicalize(&included).map_err(|e| {
                SceneError::Model(format!(
                    "{}: <include file=\"{name}\">: {}: {e}",
                    file.display(),
                    included.display()
                ))
            })?;
            pending.push(included);
        }
        seen.push(file);
    }
    Ok(absolute)
}

/// The `file` attributes of the `<include>` elements of MJCF `text`, in order.
fn included_files(text: &str) -> Vec<&str> {
    text.match_indices("<include")
        .filter_map(|(at, _)| {
            let tag = &text[at..];
            let tag = &tag[..tag.find('>').unwrap_or(tag.len())];
            let value = tag.split_once("file")?.1.trim_start().strip_prefix('=')?;
            let value = value.trim_start();
            let quote = value.chars().next().filter(|c| *c == '"' || *c == '\'')?;
            let rest = &value[1..];
            rest.find(quote).map(|end| &rest[..end])
        })
        .collect()
}

/// Whether a description's `model` names an MJCF file (`*.xml`, `*.mjcf`)
/// rather than one of our models.
fn names_a_file(model: &str) -> bool {
    model.ends_with(".xml") || model.ends_with(".mjcf")
}

/// The MJCF file a description at `description` names by `model`, relative
/// to the description's folder, made absolute; `Ok(None)` when `model` names
/// one of ours. The error (the file missing) is one line naming both paths.
pub(crate) fn beside(description: &Path, model: &str) -> Result<Option<PathBuf>, String> {
    if !names_a_file(model) {
        return Ok(None);
    }
    let file = description.parent().unwrap_or(Path::new(".")).join(model);
    std::fs::canonicalize(&file)
        .map(Some)
        .map_err(|e| format!("model `{model}`: {}: {e}", file.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn includes_are_found_in_either_quote() {
        let text = r#"<mujoco><include file="a.xml"/><asset><include  file = 'sub/b.xml' ></include></asset><included/></mujoco>"#;
        assert_eq!(included_files(text), ["a.xml", "sub/b.xml"]);
    }

    #[test]
    fn a_missing_or_oversized_include_is_one_line() {
        let dir = std::env::temp_dir().join(format!("dexgrasp-includes-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let main = dir.join("main.xml");
        std::fs::write(&main, r#"<mujoco><include file="sub/part.xml"/></mujoco>"#).unwrap();
        let e = checked_model_file(&main, "model file")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("<include file=\"sub/part.xml\">") && !e.contains('\n'),
            "{e}"
        );
        // Included from its own folder, cycles followed once.
        std::fs::write(
            dir.join("sub/part.xml"),
            r#"<mujoco><include file="../main.xml"/></mujoco>"#,
        )
        .unwrap();
        assert_eq!(
            checked_model_file(&main, "model file").unwrap(),
            std::fs::canonicalize(&main).unwrap()
        );
        // A huge include is refused before MuJoCo reads it.
        let huge = std::fs::File::create(dir.join("sub/part.xml")).unwrap();
        huge.set_len(MAX_MODEL_BYTES + 1).unwrap();
        let e = checked_model_file(&main, "model file")
            .unwrap_err()
            .to_string();
        assert!(e.contains("larger than the 64 MiB"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
