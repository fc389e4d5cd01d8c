//! Puts `memory.x` on the linker's search path, writes `OUT_DIR/robot.rs` (the robot the firmware
//! drives), copies the skill blob that the firmware embeds into `OUT_DIR/skill.bin` and writes
//! `OUT_DIR/tick_work.rs` (the watchdog test's injected work).
//!
//! The robot is the robot file (`host-sim/robots/*.toml`, read and checked by `reprise_robot`)
//! named by `REPRISE_ROBOT` at build time, by default the pusher's
//! (`../host-sim/robots/planar-pusher.toml`): `robot.rs` holds its joints, basis functions per
//! joint and profile as constants. The blob is `skill.bin` beside this file (the pusher's), or the
//! file named by `REPRISE_BLOB` at build time (`cargo xtask qemu` uses it for the other robots'
//! blobs and for the corrupted and implausible ones); a blob whose header names another shape than
//! the robot's is refused here, naming both.
//! `REPRISE_TICK_WORK=<cycles>` makes every tick burn that many extra cycles (default 0; `cargo xtask
//! qemu` uses it to check that overrunning ticks trip the watchdog), or only the tick numbered
//! `REPRISE_TICK_WORK_AT=<n>` when that is set too (a single stall).

use std::path::PathBuf;
use std::{env, fs};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(env::var("OUT_DIR")?);
    let dir = PathBuf::from(env::var("CARGO_MANIFEST_DIR")?);
    fs::copy(dir.join("memory.x"), out.join("memory.x"))?;
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");

    let robot_file = match env::var_os("REPRISE_ROBOT") {
        Some(p) => PathBuf::from(p),
        None => dir.join("../host-sim/robots/planar-pusher.toml"),
    };
    let robot = reprise_robot::Robot::read(&robot_file)?;
    let (joints, basis) = (robot.joints.len(), robot.skill.basis_per_joint);
    fs::write(
        out.join("robot.rs"),
        format!(
            "// The robot file {:?} ({}), `REPRISE_ROBOT` at build time.\n\
             /// Joints this firmware drives (the blob must match).\n\
             pub const JOINTS: usize = {joints};\n\
             /// Basis functions per joint (the blob must match).\n\
             pub const BASIS: usize = {basis};\n\
             /// The robot profile this controller enforces (compiled in from the robot file; the\n\
             /// blob's limits never widen it).\n\
             pub const PROFILE: RobotProfile<f32, JOINTS> = {};\n",
            robot.name,
            robot_file.display(),
            robot.rust_profile()
        ),
    )?;
    println!("cargo:rerun-if-env-changed=REPRISE_ROBOT");
    println!("cargo:rerun-if-changed={}", robot_file.display());

    let blob = match env::var_os("REPRISE_BLOB") {
        Some(p) => PathBuf::from(p),
        None => dir.join("skill.bin"),
    };
    let bytes = fs::read(&blob)
        .map_err(|e| format!("cannot read the skill blob {}: {e}", blob.display()))?;
    // A blob of another robot is a build mistake, not a test of the firmware's refusal: say so
    // here (a blob whose header is damaged still reaches the firmware, which refuses it).
    if let (Some(b"RPRS"), Some(&j), Some(&b)) = (bytes.get(..4), bytes.get(5), bytes.get(6))
        && (usize::from(j), usize::from(b)) != (joints, basis)
    {
        return Err(format!(
            "the skill blob {} is {j} joints x {b} basis functions; the robot {} ({}) takes \
             {joints} x {basis}: set REPRISE_BLOB to a blob of that robot",
            blob.display(),
            robot.name,
            robot_file.display()
        )
        .into());
    }
    fs::write(out.join("skill.bin"), &bytes)?;
    println!("cargo:rerun-if-env-changed=REPRISE_BLOB");

    let number = |var: &str| -> Result<String, String> {
        match env::var(var) {
            Ok(v) if !v.trim().is_empty() => {
                let n: u32 = v
                    .trim()
                    .parse()
                    .map_err(|e| format!("{var}={v:?} is not a count: {e}"))?;
                Ok(format!("Some({n})"))
            }
            _ => Ok("None".to_owned()),
        }
    };
    let (work, at) = (
        number("REPRISE_TICK_WORK")?,
        number("REPRISE_TICK_WORK_AT")?,
    );
    fs::write(
        out.join("tick_work.rs"),
        format!(
            "/// Busy cycles added to every tick (`REPRISE_TICK_WORK` at build time; none normally).\n\
             pub const INJECTED_TICK_WORK: Option<u32> = {work};\n\
             /// The one tick (counted from 1) that gets them, if not every tick\n\
             /// (`REPRISE_TICK_WORK_AT`).\n\
             pub const INJECTED_TICK_WORK_AT: Option<u32> = {at};\n"
        ),
    )?;
    println!("cargo:rerun-if-env-changed=REPRISE_TICK_WORK");
    println!("cargo:rerun-if-env-changed=REPRISE_TICK_WORK_AT");
    println!("cargo:rerun-if-changed={}", blob.display());
    Ok(())
}
