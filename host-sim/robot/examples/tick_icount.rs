//! The per-robot tick cost behind `cargo xtask icount`: replays a shipped robot's example blob
//! (`reprise_robot::examples`) through [`one_tick`], an `#[inline(never)]` function that callgrind
//! collects alone (`valgrind --tool=callgrind --toggle-collect='*one_tick*'`); the xtask divides
//! the collected instructions by the ticks run and sets them beside the C call's.
//!
//! `tick_icount ROBOTS_DIR PUSHER_BLOB ROBOT`: prints the ticks run and the digest (the host's).
//! `tick_icount ROBOTS_DIR PUSHER_BLOB ROBOT subticks`: the same through [`one_sub_tick`]
//! ([`SubTicks::next`] at `reprise_robot::examples::SUBTICK_RATE`), counting sub-ticks.

use reprise_core::blob::{self, SkillBlob};
use reprise_core::{Fnv1a64, Replay, Setpoint, SetpointSink, SubTicks};
use std::hint::black_box;

/// One tick's work: evaluate, limit.
#[inline(never)]
fn one_tick<const J: usize, const B: usize>(replay: &mut Replay<J, B>) -> Option<Setpoint<J>> {
    black_box(replay).tick()
}

/// One sub-tick's work: the next sub-tick setpoint, interpolated from the slowed tick replay.
#[inline(never)]
fn one_sub_tick<const J: usize, const B: usize>(inner: &mut SubTicks<J, B>) -> Option<Setpoint<J>> {
    black_box(inner).next()
}

fn run<const J: usize, const B: usize>(
    ex: &reprise_robot::examples::Example,
    sub: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let skill: SkillBlob<J, B> = blob::decode(&ex.blob)?;
    let profile = ex.robot.profile::<J>("")?.to_f32();
    if sub {
        let rate = reprise_robot::examples::SUBTICK_RATE;
        let mut inner = SubTicks::new(&skill, &profile, rate)?;
        let mut sink = Fnv1a64::new();
        let mut n = 0u32;
        while let Some(sp) = one_sub_tick(&mut inner) {
            sink.setpoint(black_box(&sp));
            n += 1;
        }
        println!("ticks: {n}");
        println!("digest: {:016x}", sink.digest());
        return Ok(());
    }
    let mut replay = Replay::new(&skill, &profile)?;
    let mut sink = Fnv1a64::new();
    let mut ticks = 0u32;
    while let Some(sp) = one_tick(&mut replay) {
        sink.setpoint(black_box(&sp));
        ticks += 1;
    }
    println!("ticks: {ticks}");
    println!("digest: {:016x}", sink.digest());
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (dir, pusher, robot, sub) = match args.as_slice() {
        [d, p, r] => (d, p, r, false),
        [d, p, r, s] if s == "subticks" => (d, p, r, true),
        _ => return Err("usage: tick_icount ROBOTS_DIR PUSHER_BLOB ROBOT [subticks]".into()),
    };
    let examples = reprise_robot::examples::examples(dir.as_ref(), &std::fs::read(pusher)?)?;
    let ex = examples
        .iter()
        .find(|e| e.robot.name == *robot)
        .ok_or_else(|| format!("no example robot {robot}"))?;
    match ex.shape.as_str() {
        "3x6" => run::<3, 6>(ex, sub),
        "7x8" => run::<7, 8>(ex, sub),
        "1x10" => run::<1, 10>(ex, sub),
        other => Err(format!("no tick_icount for shape {other}").into()),
    }
}
