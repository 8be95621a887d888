//! Helpers shared by the root package's end-to-end tests.
#![allow(dead_code)] // each test crate uses a different subset

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The `stepflex` binary under test.
pub fn stepflex() -> Command {
    Command::new(env!("CARGO_BIN_EXE_stepflex"))
}

/// `stepflex ARGS` with `input` on its standard input; its output once it has exited.
pub fn with_stdin(args: &[&str], input: &[u8]) -> Output {
    let mut child = stepflex()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("stepflex starts");
    child
        .stdin
        .take()
        .expect("piped stdin")
        .write_all(input)
        .expect("stdin written");
    child.wait_with_output().expect("stepflex exits")
}

/// A program of `examples/gcode/`.
pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/gcode")
        .join(name)
}

/// The real-slicer corpus: `$STEPFLEX_CORPUS` (a missing folder is then a failure), else
/// `../shared/gcode` beside the workspace, else `None` (the caller skips, saying so).
pub fn corpus_dir() -> Option<PathBuf> {
    shared_dir("STEPFLEX_CORPUS", "gcode")
}

/// The Klipper reference data: `$STEPFLEX_KLIPPER`, else `../shared/klipper`, else `None`.
pub fn klipper_dir() -> Option<PathBuf> {
    shared_dir("STEPFLEX_KLIPPER", "klipper")
}

/// `$VAR` (a missing folder is then a failure), else `../shared/NAME` beside the workspace,
/// else `None` (the caller skips, saying so).
fn shared_dir(var: &str, name: &str) -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os(var) {
        let dir = PathBuf::from(dir);
        assert!(dir.is_dir(), "{var}={} is not a folder", dir.display());
        return Some(dir);
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(name);
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("{name} data not found at {}: skipped", dir.display());
        None
    }
}

/// A fresh, empty temporary folder for one test.
pub fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stepflex-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `stepflex SUBCOMMAND ARGS --json`, which must succeed; the JSON document it prints.
pub fn json_of(subcommand: &str, args: &[&str]) -> serde_json::Value {
    let out = stepflex()
        .arg(subcommand)
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "stepflex {subcommand} {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("--json prints one JSON object")
}

/// `stepflex run ARGS --json`, which must succeed; the summary document.
pub fn run_json(args: &[&str]) -> serde_json::Value {
    json_of("run", args)
}
