//! Running the `sins` binary from the command-line tests (`cargo test` builds it for them).
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// The `sins` binary with `subcommand` as its first argument.
pub fn command(subcommand: &str) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sins"));
    c.arg(subcommand);
    c
}

/// A shipped sample input of `sins-nav/examples/data`.
pub fn data(file: &str) -> PathBuf {
    repo("sins-nav/examples/data").join(file)
}

/// A path inside the repository.
pub fn repo(path: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(path)
}

/// A fresh scratch directory for one test.
pub fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sins-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// What a run gave.
pub struct Run {
    pub status: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `sins subcommand args…`.
pub fn run(subcommand: &str, args: &[&str]) -> Run {
    let out = command(subcommand)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("sins {subcommand}: {e}"));
    Run {
        status: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into(),
        stderr: String::from_utf8_lossy(&out.stderr).into(),
    }
}
