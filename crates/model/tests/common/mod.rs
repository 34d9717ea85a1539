//! Shared by the model's integration tests: where the Codac reference files are.

/// A file of the Codac reference folder (`testdata/codac`); a
/// missing folder fails the test with a clear message rather than skipping it.
pub fn codac(name: &str) -> String {
    let p = format!("{}/../../testdata/codac/{name}", env!("CARGO_MANIFEST_DIR"));
    assert!(
        std::path::Path::new(&p).is_file(),
        "missing {p} (testdata/codac is part of the repository)"
    );
    p
}
