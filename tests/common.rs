//! Shared helpers for the workspace tests.
#![allow(dead_code)]

use std::path::PathBuf;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn case_path(name: &str) -> PathBuf {
    root().join("cases").join(name)
}

pub fn load(name: &str, set: &[&str]) -> sph_core::Case {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    sph_io::load_case(&case_path(name), &set).expect("shipped case loads")
}

/// A fresh, empty folder under the target directory for one test's output.
pub fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Run a case to completion into a fresh scratch folder named `name`; returns the folder.
pub fn run_into(name: &str, case: &sph_core::Case) -> PathBuf {
    let out = scratch(name);
    let opts = sph_io::RunOptions {
        out: out.clone(),
        threads: None,
        overwrite: true,
        ..Default::default()
    };
    let s = sph_io::run_case(case, &opts, &mut sph_io::Quiet).unwrap();
    assert_eq!(s.status, "completed", "{}", s.message);
    out
}
