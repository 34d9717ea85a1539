//! Helpers the CLI's integration tests share: run the binary, read its output, scratch
//! directories, the repository's test data.
#![allow(dead_code)] // each test file uses its own subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `setloc` binary built for these tests.
pub fn setloc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_setloc"))
        .args(args)
        .output()
        .expect("run setloc")
}

/// The standard error of a run, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh empty directory under the target dir, named after the test.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `testdata/<rel>` of the repository.
pub fn testdata(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata")
        .join(rel)
}

/// Each command of `cmds` with `flag bad`, for every value of `bads`, exits 2 with an error
/// naming the flag and the quoted value.
pub fn assert_bad_flag_values(cmds: &[Vec<&str>], flag: &str, bads: &[&str]) {
    for bad in bads {
        for cmd in cmds {
            let mut args = cmd.clone();
            args.extend([flag, bad]);
            let o = setloc(&args);
            assert_eq!(o.status.code(), Some(2), "{args:?}");
            let e = stderr(&o);
            assert!(
                e.contains(flag) && e.contains(&format!("'{bad}'")),
                "{args:?}: {e}"
            );
        }
    }
}
