//! Shared by the model's integration tests: where the Codac reference files are.

/// A file of the Codac reference folder (`../shared/bench/codac`, beside the repository); a
/// missing folder fails the test with a clear message rather than skipping it.
pub fn codac(name: &str) -> String {
    let p = format!(
        "{}/../../../shared/bench/codac/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    assert!(
        std::path::Path::new(&p).is_file(),
        "missing {p} (the shared folder must sit beside the repository)"
    );
    p
}
