//! `cargo xtask icount`: instructions per control tick, counted by callgrind (repeatable to the
//! instruction, unlike a timing).
//!
//! Builds `core/examples/tick_icount.rs` (release), runs it on `firmware-example/skill.bin` under
//! `valgrind --tool=callgrind --toggle-collect=*one_tick*` (only the `#[inline(never)]` tick function,
//! with everything it calls, is counted), and prints the collected instructions divided by the ticks
//! run: `instructions_per_tick: N`. Installs valgrind from Debian's packages when missing.
//!
//! Then per shipped robot ([`per_robot`]): the Rust tick of its example blob and the C call
//! `reprise_replay_tick` of the same blob, one line each, `instructions_per_tick_ROBOT: rust R, c C
//! (…)`; and the sub-tick call at `reprise_robot::examples::SUBTICK_RATE` per tick,
//! `instructions_per_sub_tick_ROBOT: rust R, c C (…)` (`SubTicks::next`,
//! `reprise_subticks_next`).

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
/// with the library as the C firmware links it (the examples' shapes) and with every shape; fails
/// beyond the goals of the pusher and the 7-joint arm (300 and 800 instructions, the C call of
/// the firmware's library at most 5 % over the Rust one).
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
    for ex in &examples {
        let name = ex.robot.name.as_str();
        let r = per_tick(
            &rust,
            &[&robots.to_string_lossy(), &pusher.to_string_lossy(), name],
            "*one_tick*",
            &dir.join(format!("rust-{name}.out")),
        )?;
        let c_call = |shapes: Option<&str>, tag: &str| -> Result<u64> {
            let c_test = crate::cfirmware::build_host_test(ex, shapes, &dir.join(tag).join(name))?;
            per_tick(
                &c_test,
                &["--loop", "1"],
                "reprise_replay_tick",
                &dir.join(format!("c-{tag}-{name}.out")),
            )
        };
        let c = c_call(Some(&shapes), "firmware-shapes")?;
        let c_all = c_call(None, "all-shapes")?;
        // The sub-tick call at the examples' rate, from C and from Rust.
        let rate = reprise_robot::examples::SUBTICK_RATE;
        let c_sub = per_tick(
            &dir.join("firmware-shapes").join(name).join("host_test"),
            &["--subloop", "1"],
            "reprise_subticks_next",
            &dir.join(format!("c-sub-{name}.out")),
        )?;
        let r_sub = per_tick(
            &rust,
            &[
                &robots.to_string_lossy(),
                &pusher.to_string_lossy(),
                name,
                "subticks",
            ],
            "*one_sub_tick*",
            &dir.join(format!("rust-sub-{name}.out")),
        )?;
        println!(
            "instructions_per_sub_tick_{name}: rust {r_sub}, c {c_sub} ({:+.1} %), at {rate} \
             sub-ticks per tick",
            100.0 * (c_sub as f64 / r_sub as f64 - 1.0)
        );
        let ratio = c as f64 / r as f64;
        let pct = |x: u64| 100.0 * (x as f64 / r as f64 - 1.0);
        println!(
            "instructions_per_tick_{name}: rust {r}, c {c} ({:+.1} %; library of the shapes {shapes}), c {c_all} ({:+.1} %; every shape), {} joints x {} basis",
            pct(c),
            pct(c_all),
            ex.robot.joints.len(),
            ex.robot.skill.basis_per_joint
        );
        let goal = match ex.shape.as_str() {
            "3x6" => Some(300),
            "7x8" => Some(800),
            _ => None,
        };
        // The goals are set for the pusher and the 7-joint arm; the C call's fixed cost (about
        // 10 instructions: the state's marker, the shape's dispatch, the copy into the C
        // setpoint) is printed for the single axis, where it is more than 5 % of a short tick.
        if let Some(goal) = goal {
            ensure!(r <= goal, "{name}: {r} instructions per tick, goal {goal}");
            ensure!(
                ratio <= 1.05,
                "{name}: the C call costs {c} instructions per tick, more than 5 % over Rust's {r}"
            );
        }
    }
    Ok(())
}
