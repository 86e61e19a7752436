//! The built binary, run to success: its standard output, or a failed test that shows its
//! standard error.

use std::path::Path;
use std::process::Command;

/// `armlab ARGS…` in `dir`; panics (failing the test) unless it exits 0.
pub fn armlab_in(args: &[&str], dir: &Path) -> String {
    ok(
        Command::new(env!("CARGO_BIN_EXE_armlab"))
            .args(args)
            .current_dir(dir),
        args,
    )
}

/// `armlab frame ARGS…`, its text.
pub fn frame(args: &[&str]) -> String {
    ok(
        Command::new(env!("CARGO_BIN_EXE_armlab"))
            .arg("frame")
            .args(args),
        args,
    )
}

fn ok(cmd: &mut Command, args: &[&str]) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}
