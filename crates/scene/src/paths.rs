//! Files a scene names (meshes, particle beds, `.msh`), resolved against its folder.
use std::path::{Path, PathBuf};

/// `file` resolved against the folder of the scene file `scene`; if nothing is there, the
/// reason names the folder it was resolved against.
pub(crate) fn resolve(scene: &Path, file: &str) -> Result<PathBuf, String> {
    let folder = scene.parent().unwrap_or(Path::new(""));
    let path = folder.join(file);
    if path.exists() {
        return Ok(path);
    }
    let shown = if folder.as_os_str().is_empty() {
        Path::new(".")
    } else {
        folder
    };
    // the folder as the user can find it, also when the scene was named relative to `.`
    let shown = std::fs::canonicalize(shown).unwrap_or_else(|_| shown.to_path_buf());
    Err(format!(
        "no file `{file}` in {} (relative paths resolve against the scene file's folder)",
        shown.display()
    ))
}
