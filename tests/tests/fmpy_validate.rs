//! `fmpy validate` prints "No problems found." for every FMU the project ships.

use interop_tests::{SHIPPED_FMUS, fmu_path, python_tool};
use std::process::Command;

#[test]
fn fmpy_validate_finds_no_problems_in_any_fmu() {
    for name in SHIPPED_FMUS {
        let out = Command::new(python_tool("fmpy")).arg("validate").arg(fmu_path(name)).output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success() && text.contains("No problems found."), "fmpy validate {name}.fmu: {text}{}", String::from_utf8_lossy(&out.stderr));
    }
}
