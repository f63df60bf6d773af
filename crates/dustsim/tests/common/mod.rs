//! Helpers shared by the end-to-end tests of the `dustsim` command.
#![allow(dead_code)] // each test file uses some of them

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `dustsim` with `args` in `cwd` and waits for it.
pub fn dustsim(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dustsim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("dustsim starts")
}

/// A new empty folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dustsim-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The standard error of a finished command, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// The repository's root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The drop test example with the spheres starting just above the plate, shortened to
/// `duration`, as text.
pub fn short_drop_test_text(duration: &str) -> String {
    include_str!("../../../../examples/drop-test/scenario.toml")
        .replace("duration = \"0.5 s\"", &format!("duration = \"{duration}\""))
        .replace("region = { box = { min = [\"-100 mm\", \"-100 mm\", \"245 mm\"], max = [\"100 mm\", \"100 mm\", \"255 mm\"] } }",
                 "region = { box = { min = [\"-50 mm\", \"-50 mm\", \"2 mm\"], max = [\"50 mm\", \"50 mm\", \"12 mm\"] } }")
}

/// [`short_drop_test_text`] written to `dir/drop.toml`.
pub fn short_drop_test(dir: &Path, duration: &str) -> PathBuf {
    let path = dir.join("drop.toml");
    std::fs::write(&path, short_drop_test_text(duration)).unwrap();
    path
}

/// `path` as a `&str`.
pub fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Checks that a laboratory test's `result.json` holds exactly the values
/// `dustsim_analysis::laboratory::value_names` lists for its test (what a calibration target
/// may name before anything runs).
pub fn assert_value_names(json: &serde_json::Value) {
    let test = json["test"].as_str().expect("result.json names its test");
    let mut listed: Vec<&str> = dustsim_analysis::laboratory::value_names(test)
        .unwrap_or_else(|| panic!("no value list for test {test}"))
        .to_vec();
    let mut written: Vec<&str> = json["values"]
        .as_object()
        .expect("values")
        .keys()
        .map(String::as_str)
        .collect();
    listed.sort_unstable();
    written.sort_unstable();
    assert_eq!(
        written, listed,
        "the values of the {test} test's result.json"
    );
}
