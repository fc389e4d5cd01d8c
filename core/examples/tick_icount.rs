//! The tick-cost benchmark behind `cargo xtask icount`: replays a 3-joint x 6-basis blob under the
//! planar pusher's robot profile through [`one_tick`] (evaluation and limiter), an `#[inline(never)]`
//! function that callgrind collects alone
//! (`valgrind --tool=callgrind --toggle-collect='*one_tick*'`). The xtask divides the collected
//! instructions by the ticks run.
//!
//! `tick_icount [BLOB]`: the blob file (default: a built-in typical skill). Prints the ticks run and
//! the digest, which must equal the firmware's for the same blob.

use reprise_core::blob::{self, SkillBlob};
use reprise_core::{Fnv1a64, PLANAR_PUSHER_F32, Replay, Setpoint, SetpointSink};
use std::hint::black_box;

/// One tick's work: evaluate, limit.
#[inline(never)]
fn one_tick(replay: &mut Replay<3, 6>) -> Option<Setpoint<3>> {
    black_box(replay).tick()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let skill = match std::env::args_os().nth(1) {
        Some(path) => blob::decode::<3, 6>(&std::fs::read(path)?)?,
        None => SkillBlob::new(
            0.2,
            4000,
            1250,
            [[-2.0, 2.0], [-2.7, 2.7], [-2.7, 2.7]],
            [3.0; 3],
            [
                [0.0, 0.4, 0.9, 1.2, 1.0, 0.8],
                [0.0, -0.3, -0.8, -1.1, -1.3, -1.2],
                [0.0, 0.2, -0.2, 0.5, 0.9, 1.4],
            ],
        )?,
    };
    let mut replay = Replay::new(&skill, &PLANAR_PUSHER_F32)?;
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
