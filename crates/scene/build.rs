//! Records the git commit that builds the crate as `TEPHRA_GIT_COMMIT` (`summary.json`'s
//! `git_commit`); `"unknown"` outside a git checkout (a tarball build) or without git.
use std::path::Path;
use std::process::Command;

/// `git <args>`'s trimmed standard output, if git runs and succeeds.
fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
        .filter(|s| !s.is_empty())
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=TEPHRA_GIT_COMMIT={commit}");
    // Rebuild when HEAD moves: the HEAD file, the branch it names and the packed refs.
    let mut watched = vec!["HEAD".to_string(), "packed-refs".to_string()];
    watched.extend(git(&["symbolic-ref", "-q", "HEAD"]));
    for name in watched {
        // A missing file would make cargo rerun this script on every build.
        let path = git(&["rev-parse", "--git-path", &name]).filter(|p| Path::new(p).exists());
        if let Some(path) = path {
            println!("cargo:rerun-if-changed={path}");
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
