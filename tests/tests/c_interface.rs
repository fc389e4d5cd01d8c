//! The C interface (`core/capi`) from C, on the host: builds the static library (every shape),
//! compiles `core/capi/tests/host_test.c` with the system C compiler once per shipped robot
//! (`reprise_robot::examples`: its profile and blob as C), linked with `--gc-sections` so that a
//! panic path left in the library fails the link (its panic handler calls an undefined symbol),
//! and runs it: the digest of its replay must be the host's (`reprise_core::tick::digest`, the
//! code of `reprise replay --digest`), every setpoint within the profile, and every refusal the
//! error code the header names; the sub-tick calls likewise (the digest of Rust's `SubTicks` at
//! `SUBTICK_RATE`, every sub-tick within the profile at the inner rate, at rate 1 bit for bit the
//! tick's, their refusals).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn build_library(target_dir: &Path) -> PathBuf {
    let cargo = option_env!("CARGO").unwrap_or("cargo");
    let status = Command::new(cargo)
        .current_dir(root().join("core/capi"))
        .args(["build", "--release", "--target-dir"])
        .arg(target_dir)
        .env_remove("REPRISE_SHAPES")
        .status()
        .expect("cargo runs");
    assert!(status.success(), "building core/capi failed");
    target_dir.join("release/libreprise_capi.a")
}

#[test]
fn the_c_interface_replays_every_shipped_robot_as_the_host_does() {
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("c-interface");
    std::fs::create_dir_all(&tmp).unwrap();
    let lib = build_library(&tmp.join("target"));
    let blob = std::fs::read(root().join("firmware-example/skill.bin")).unwrap();
    let examples = reprise_robot::examples::examples(&root().join("host-sim/robots"), &blob)
        .expect("the shipped robots read");
    assert_eq!(examples.len(), 3);
    for ex in &examples {
        let dir = tmp.join(&ex.robot.name);
        std::fs::create_dir_all(&dir).unwrap();
        let data = dir.join("robot_data.c");
        std::fs::write(&data, ex.c_source()).unwrap();
        let exe = dir.join("host_test");
        let out = Command::new("cc")
            .args([
                "-std=c11",
                "-O2",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-ffunction-sections",
            ])
            .arg("-I")
            .arg(root().join("core/capi/include"))
            .arg("-I")
            .arg(root().join("firmware-example/c"))
            .arg(root().join("core/capi/tests/host_test.c"))
            .arg(&data)
            .arg(&lib)
            .args(["-lm", "-Wl,--gc-sections", "-o"])
            .arg(&exe)
            .output()
            .expect("the system C compiler `cc` runs");
        assert!(
            out.status.success(),
            "{}: compiling the C test failed:\n{}",
            ex.robot.name,
            String::from_utf8_lossy(&out.stderr)
        );
        let run = Command::new(&exe)
            .arg(format!("{:016x}", ex.digest))
            .arg(format!("{:016x}", ex.subtick_digest))
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&run.stdout);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(
            run.status.success(),
            "{}: the C test failed:\n{stdout}{stderr}",
            ex.robot.name
        );
        assert!(
            stdout.contains(" passed, 0 failed"),
            "{}: {stdout}",
            ex.robot.name
        );
        eprintln!("{}", stdout.trim());
    }
}
