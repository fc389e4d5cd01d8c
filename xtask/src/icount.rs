//! `cargo xtask icount`: instructions per control tick, counted by callgrind (repeatable to the
//! instruction, unlike a timing).
//!
//! Builds `core/examples/tick_icount.rs` (release), runs it on `firmware-example/skill.bin` under
//! `valgrind --tool=callgrind --toggle-collect=*one_tick*` (only the `#[inline(never)]` tick function,
//! with everything it calls, is counted), and prints the collected instructions divided by the ticks
//! run: `instructions_per_tick: N`. Installs valgrind from Debian's packages when missing.
//!
//! Then per shipped robot ([`per_robot`]: the pusher, the 7-joint arm, the single axis): the Rust
//! tick of its example blob and the C call `reprise_replay_tick` of the same blob,
//! `instructions_per_tick_ROBOT: rust R, c C (…)`; and the sub-tick call at
//! `reprise_robot::examples::SUBTICK_RATE` per tick, `instructions_per_sub_tick_ROBOT: rust R, c C
//! (…)` (`SubTicks::next`, `reprise_subticks_next`). Every row is printed before any goal is
//! checked; then the task fails naming each goal that does not hold.

use crate::qemu::{apt_install, firmware_dir, have};
use crate::{cargo, root, run};
use anyhow::{Context, Result, ensure};
use std::path::Path;
use std::process::Command;

/// `cargo xtask icount`.
pub fn icount() -> Result<()> {
    if !have("valgrind") {
        apt_install(&["valgrind"])?;
    }
    run(cargo().current_dir(root()).args([
        "build",
        "--release",
        "-p",
        "reprise-core",
        "--example",
        "tick_icount",
    ]))?;
    let bench = crate::target_dir().join("release/examples/tick_icount");
    let dir = crate::scratch_dir();
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let per = per_tick(
        &bench,
        &[&firmware_dir().join("skill.bin").to_string_lossy()],
        "*one_tick*",
        &dir.join("callgrind.out"),
    )?;
    println!("instructions_per_tick: {per} (3 joints x 6 basis functions, f32)");
    per_robot()
}

/// Collected instructions per tick of `program args` under callgrind, collecting `toggle`.
fn per_tick(program: &Path, args: &[&str], toggle: &str, out_file: &Path) -> Result<u64> {
    let mut cmd = Command::new("valgrind");
    cmd.arg("--tool=callgrind")
        .arg(format!("--toggle-collect={toggle}"))
        .arg(format!("--callgrind-out-file={}", out_file.display()))
        .arg(program)
        .args(args);
    eprintln!("xtask: running {cmd:?}");
    let out = cmd
        .output()
        .with_context(|| format!("could not start {cmd:?}"))?;
    ensure!(
        out.status.success(),
        "{} failed under valgrind: {}",
        program.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let ticks: u64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("ticks: "))
        .context("no `ticks:` line")?
        .trim()
        .parse()
        .context("bad tick count")?;
    let profile = std::fs::read_to_string(out_file)
        .with_context(|| format!("cannot read {}", out_file.display()))?;
    let total: u64 = profile
        .lines()
        .find_map(|l| l.strip_prefix("summary: ").or(l.strip_prefix("totals: ")))
        .context("no summary line in the callgrind output")?
        .split_whitespace()
        .next()
        .context("empty summary line")?
        .parse()
        .context("bad instruction count")?;
    ensure!(ticks > 0 && total > 0, "nothing was counted");
    Ok(total.div_ceil(ticks))
}

/// Per shipped robot: the Rust tick (`host-sim/robot/examples/tick_icount.rs`) and the C call
/// (`reprise_replay_tick` from `core/capi/tests/host_test.c`, the host library at opt-level 3),
/// with the library as the C firmware links it (the examples' shapes) and with every shape; then
/// the sub-tick call (`SubTicks::next`, `reprise_subticks_next`) at the examples' rate. Every row
/// is measured and printed first; then it fails, naming each goal that does not hold
/// ([`goal_misses`]).
fn per_robot() -> Result<()> {
    run(cargo().current_dir(root()).args([
        "build",
        "--release",
        "-p",
        "reprise-robot",
        "--example",
        "tick_icount",
    ]))?;
    let rust = crate::target_dir().join("release/examples/tick_icount");
    let dir = crate::scratch_dir().join("icount");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let robots = root().join("host-sim").join("robots");
    let pusher = firmware_dir().join("skill.bin");
    let examples = crate::cfirmware::examples()?;
    let shapes: Vec<&str> = examples.iter().map(|e| e.shape.as_str()).collect();
    let shapes = shapes.join(",");
    let rate = reprise_robot::examples::SUBTICK_RATE;
    let mut rows = Vec::new();
    for ex in &examples {
        let name = ex.robot.name.as_str();
        let rust_args = |extra: Option<&str>| {
            let mut a = vec![
                robots.to_string_lossy().into_owned(),
                pusher.to_string_lossy().into_owned(),
                name.to_string(),
            ];
            a.extend(extra.map(str::to_string));
            a
        };
        let rust_count = |extra: Option<&str>, toggle: &str, tag: &str| -> Result<u64> {
            let args = rust_args(extra);
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            per_tick(&rust, &args, toggle, &dir.join(format!("{tag}-{name}.out")))
        };
        let c_test = |shapes: Option<&str>, tag: &str| {
            crate::cfirmware::build_host_test(ex, shapes, &dir.join(tag).join(name))
        };
        let firmware_test = c_test(Some(&shapes), "firmware-shapes")?;
        let every_test = c_test(None, "all-shapes")?;
        let c_count = |exe: &Path, mode: &str, toggle: &str, tag: &str| -> Result<u64> {
            per_tick(
                exe,
                &[mode, "1"],
                toggle,
                &dir.join(format!("{tag}-{name}.out")),
            )
        };
        let row = Row {
            name: name.to_string(),
            shape: ex.shape.clone(),
            rust_tick: rust_count(None, "*one_tick*", "rust")?,
            c_tick: c_count(
                &firmware_test,
                "--loop",
                "reprise_replay_tick",
                "c-firmware-shapes",
            )?,
            c_tick_every_shape: c_count(
                &every_test,
                "--loop",
                "reprise_replay_tick",
                "c-all-shapes",
            )?,
            rust_sub_tick: rust_count(Some("subticks"), "*one_sub_tick*", "rust-sub")?,
            c_sub_tick: c_count(
                &firmware_test,
                "--subloop",
                "reprise_subticks_next",
                "c-sub",
            )?,
        };
        let pct = |x: u64, of: u64| 100.0 * (x as f64 / of as f64 - 1.0);
        println!(
            "instructions_per_tick_{name}: rust {}, c {} ({:+.1} %; library of the shapes \
             {shapes}), c {} ({:+.1} %; every shape), {} joints x {} basis",
            row.rust_tick,
            row.c_tick,
            pct(row.c_tick, row.rust_tick),
            row.c_tick_every_shape,
            pct(row.c_tick_every_shape, row.rust_tick),
            ex.robot.joints.len(),
            ex.robot.skill.basis_per_joint
        );
        println!(
            "instructions_per_sub_tick_{name}: rust {}, c {} ({:+.1} %), at {rate} sub-ticks per \
             tick",
            row.rust_sub_tick,
            row.c_sub_tick,
            pct(row.c_sub_tick, row.rust_sub_tick),
        );
        rows.push(row);
    }
    let misses = goal_misses(&rows);
    for m in &misses {
        eprintln!("xtask: goal not met: {m}");
    }
    ensure!(
        misses.is_empty(),
        "{} goal(s) not met: {}",
        misses.len(),
        misses.join("; ")
    );
    Ok(())
}

/// One shipped robot's counts (instructions per tick or per sub-tick).
#[derive(Debug, Clone, PartialEq)]
struct Row {
    name: String,
    shape: String,
    rust_tick: u64,
    c_tick: u64,
    c_tick_every_shape: u64,
    rust_sub_tick: u64,
    c_sub_tick: u64,
}

/// The C tick's largest cost over the Rust tick (percent).
const C_OVER_RUST_PCT: u64 = 5;

/// The Rust tick's goal of a shape, if it has one: 300 instructions for the pusher's 3 x 6, 800
/// for the 7-joint arm's 7 x 8.
fn tick_goal(shape: &str) -> Option<u64> {
    match shape {
        "3x6" => Some(300),
        "7x8" => Some(800),
        _ => None,
    }
}

/// Each goal the rows miss, worded: the Rust tick of the pusher and of the 7-joint arm within its
/// [`tick_goal`], and every robot's C tick (the firmware's library) at most [`C_OVER_RUST_PCT`]
/// percent over its Rust tick. The sub-tick calls are measured and printed, not held to a goal.
fn goal_misses(rows: &[Row]) -> Vec<String> {
    let mut out = Vec::new();
    for r in rows {
        if let Some(goal) = tick_goal(&r.shape)
            && r.rust_tick > goal
        {
            out.push(format!(
                "{} ({}): the Rust tick costs {} instructions, goal {goal}",
                r.name, r.shape, r.rust_tick
            ));
        }
        if r.c_tick * 100 > r.rust_tick * (100 + C_OVER_RUST_PCT) {
            out.push(format!(
                "{} ({}): the C tick costs {} instructions, {:+.1} % over the Rust tick's {}, \
                 goal at most +{C_OVER_RUST_PCT} %",
                r.name,
                r.shape,
                r.c_tick,
                100.0 * (r.c_tick as f64 / r.rust_tick as f64 - 1.0),
                r.rust_tick,
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(shape: &str, rust_tick: u64, c_tick: u64) -> Row {
        Row {
            name: format!("robot-{shape}"),
            shape: shape.into(),
            rust_tick,
            c_tick,
            c_tick_every_shape: c_tick,
            rust_sub_tick: 100,
            c_sub_tick: 200,
        }
    }

    #[test]
    fn every_missed_goal_is_named() {
        let rows = [
            row("3x6", 301, 400),
            row("7x8", 801, 801),
            row("1x10", 129, 136),
        ];
        let misses = goal_misses(&rows);
        assert_eq!(misses.len(), 4, "{misses:?}");
        assert!(misses[0].contains("robot-3x6") && misses[0].contains("goal 300"));
        assert!(misses[1].contains("+32.9 %"), "{}", misses[1]);
        assert!(misses[2].contains("robot-7x8") && misses[2].contains("goal 800"));
        // 136 over 129 is +5.4 %: a shape without a tick goal still has the C goal.
        assert!(misses[3].contains("robot-1x10") && misses[3].contains("+5.4 %"));
    }

    #[test]
    fn goals_that_hold_are_not_named() {
        // 5 % over exactly is within the goal; the sub-ticks have none.
        let rows = [
            row("3x6", 260, 273),
            row("7x8", 614, 603),
            row("1x10", 129, 135),
        ];
        assert!(goal_misses(&rows).is_empty());
    }
}
