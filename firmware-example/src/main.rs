//! Reprise firmware example: replays a learned skill at its robot's control tick on a Cortex-M4F.
//!
//! Runs on QEMU's `mps2-an386` machine (see `.cargo/config.toml`); `cargo xtask qemu` builds and runs
//! it for every shipped robot (the planar pusher at 4 ms, the 7-joint arm and the single axis at
//! 1 ms) and compares its digest with `reprise replay --digest` on the same blob.
//!
//! The robot is a robot file (`host-sim/robots/*.toml`, `REPRISE_ROBOT` at build time, default the
//! pusher's), compiled in by `build.rs` as [`JOINTS`], [`BASIS`] and [`PROFILE`].
//!
//! 1. Decode and verify the embedded blob ([`reprise_core::blob::decode`]), then check it against the
//!    compiled robot profile ([`PROFILE`], [`Replay::new`]: tick, tick count, limits, and one pass
//!    over the mean trajectory for range and speed). On failure: hold the safe posture
//!    ([`SetpointSink::safe_hold`]: every joint stays where it is, zero velocity, the movement never
//!    starts), print `blob rejected: <error> (error code <c>)` or
//!    `blob refused by the robot profile: <error> (error code <c>)` and exit with status `10 + c`
//!    (11-19 for a blob that does not decode, 21-26 for one beyond the profile).
//! 2. Configure SysTick from [`CORE_CLOCK_HZ`] and the profile's tick: one exception per tick.
//! 3. Every tick: evaluate the next setpoint ([`Replay::tick`], limited to the profile) and hand it to
//!    the output trait; under QEMU the [`QemuSink`] folds it into the FNV-1a digest and prints every
//!    [`PRINT_EVERY`]-th setpoint. Every tick that fires while a tick's work is still running is an
//!    overrun: a period missed (work of 2.5 periods misses two). A missed period is not served late:
//!    the next setpoint waits for the next tick, so a stall delays the movement and never squeezes
//!    the missed setpoints into a burst. The tick watchdog allows [`OVERRUN_BUDGET`] overruns per
//!    run; the next one ends the run: safe hold, `watchdog: …` and exit status [`EXIT_WATCHDOG`].
//! 4. After the last tick: command [`Replay::hold`] (the joints brake to rest within the acceleration
//!    limit, then hold still) until at rest and for at least [`HOLD_TICKS`] ticks (a real controller
//!    holds until told otherwise), then print `digest: <hex>` (the movement's ticks only, as the host
//!    computes it) as the last line and exit 0.
//!
//! The blob is `skill.bin` beside `Cargo.toml` (the pusher's), embedded with `include_bytes!` by way
//! of `build.rs`, which takes another file when `REPRISE_BLOB` is set at build time. `REPRISE_TICK_WORK=<cycles>` at
//! build time adds that much busy work to every tick ([`INJECTED_TICK_WORK`], none by default), or to
//! the one tick `REPRISE_TICK_WORK_AT=<n>` ([`INJECTED_TICK_WORK_AT`]): how `cargo xtask qemu`
//! checks the watchdog.
#![no_std]
#![no_main]

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use reprise_core::blob::{self, BlobError};
use reprise_core::{Fnv1a64, ProfileError, Replay, RobotProfile, Setpoint, SetpointSink};
use semihosting::{println, process};

/// The core clock that drives SysTick (`SystClkSource::Core`): QEMU's mps2-an386 models the board's
/// 25 MHz SYSCLK. Every timing of the firmware derives from this one constant and the blob's tick.
pub const CORE_CLOCK_HZ: u32 = 25_000_000;
// `JOINTS`, `BASIS` and `PROFILE`: the robot file's (build.rs, from `REPRISE_ROBOT`).
include!(concat!(env!("OUT_DIR"), "/robot.rs"));

/// Ticks to hold the final setpoint before exiting under QEMU (100 ms at 4 ms, 25 ms at 1 ms).
pub const HOLD_TICKS: u32 = 25;
/// Print every n-th setpoint over semihosting.
pub const PRINT_EVERY: u32 = 250;
/// Exit status on a rejected blob: this plus [`BlobError::code`] (11-19) or [`ProfileError::code`]
/// (21-26).
pub const EXIT_BLOB_REJECTED: i32 = 10;
/// Exit status when the tick watchdog trips.
pub const EXIT_WATCHDOG: i32 = 30;
/// Tick overruns tolerated per run; one more trips the watchdog (safe hold, [`EXIT_WATCHDOG`]). An
/// overrun is a tick raised while a tick's work still runs, i.e. a period missed by work longer than
/// the tick (the pusher's replay needs under 0.4 % of its 4 ms); a few missed periods delay the
/// movement by a tick each, more mean the controller cannot keep its rate.
pub const OVERRUN_BUDGET: u32 = 3;
/// SysTick reload for the profile's tick: `CORE_CLOCK_HZ * tick - 1` (99 999 for 4 ms at 25 MHz,
/// 24 999 for 1 ms).
pub const RELOAD: u32 = {
    let cycles = CORE_CLOCK_HZ as u64 * PROFILE.tick_us as u64 / 1_000_000;
    assert!(
        cycles >= 2 && cycles <= 1 << 24,
        "the tick does not fit SysTick's 24-bit counter"
    );
    (cycles - 1) as u32
};

// `INJECTED_TICK_WORK`: busy cycles added to every tick, or to tick `INJECTED_TICK_WORK_AT` only
// (build.rs, from `REPRISE_TICK_WORK` and `REPRISE_TICK_WORK_AT`).
include!(concat!(env!("OUT_DIR"), "/tick_work.rs"));

/// The skill blob in flash.
static BLOB: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/skill.bin"));

/// SysTick exceptions raised so far.
static RAISED: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    RAISED.fetch_add(1, Ordering::Release);
}

/// The output stage under QEMU: folds every setpoint into the digest, prints some of them.
pub struct QemuSink {
    digest: Fnv1a64,
    seen: u32,
}

impl SetpointSink<JOINTS> for QemuSink {
    fn setpoint(&mut self, sp: &Setpoint<JOINTS>) {
        SetpointSink::<JOINTS>::setpoint(&mut self.digest, sp);
        self.seen = self.seen.wrapping_add(1);
        if self.seen.is_multiple_of(PRINT_EVERY) {
            // Integers in micro-units: float formatting would add about 10 KiB of flash.
            let (q, qd) = (sp.position.map(micro), sp.velocity.map(micro));
            match (q.as_slice(), qd.as_slice()) {
                // Three joints (the pusher) by one format string: 440 bytes less flash than the
                // loop below, which the compiler then leaves out (`JOINTS` is a constant).
                (&[q0, q1, q2], &[v0, v1, v2]) => println!(
                    "tick {}: q = [{}, {}, {}] urad, qd = [{}, {}, {}] urad/s",
                    self.seen, q0, q1, q2, v0, v1, v2
                ),
                _ => println!(
                    "tick {}: q = {} urad, qd = {} urad/s",
                    self.seen,
                    Micro(&q),
                    Micro(&qd)
                ),
            }
        }
    }

    fn safe_hold(&mut self) {
        println!("safe posture: holding every joint at its current position, zero velocity");
    }
}

/// Joint values in micro-units, printed as `[a, b, c]`.
struct Micro<'a>(&'a [i32; JOINTS]);

impl core::fmt::Display for Micro<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("[")?;
        for (j, x) in self.0.iter().enumerate() {
            if j > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{x}")?;
        }
        f.write_str("]")
    }
}

/// `x * 1e6`, rounded to an integer (saturating: +-3.4e38 rad prints as +-2147483647 urad).
fn micro(x: f32) -> i32 {
    let m = x * 1e6;
    (if m < 0.0 { m - 0.5 } else { m + 0.5 }) as i32
}

fn reject(sink: &mut QemuSink, err: BlobError) -> ! {
    sink.safe_hold();
    println!("blob rejected: {} (error code {})", err, err.code());
    process::exit(EXIT_BLOB_REJECTED + i32::from(err.code()))
}

/// Report a profile refusal in integer micro-units (`ProfileError`'s `Display` formats floats, which
/// would add about 30 KiB of float-formatting code to the flash), hold safely and exit `10 + code`.
fn refuse(sink: &mut QemuSink, err: ProfileError) -> ! {
    sink.safe_hold();
    let code = err.code();
    match err {
        ProfileError::TickPeriod {
            blob_us,
            profile_us,
        } => println!(
            "blob refused by the robot profile: tick {} us, the controller's is {} us (error code {})",
            blob_us, profile_us, code
        ),
        ProfileError::TickCount { ticks, max } => println!(
            "blob refused by the robot profile: {} ticks, at most {} (error code {})",
            ticks, max, code
        ),
        ProfileError::PositionLimits {
            joint,
            min,
            max,
            profile_min,
            profile_max,
        } => println!(
            "blob refused by the robot profile: joint {}: limits [{}, {}] urad beyond the robot's [{}, {}] urad (error code {})",
            joint,
            micro(min),
            micro(max),
            micro(profile_min),
            micro(profile_max),
            code
        ),
        ProfileError::VelocityLimit { joint, limit, max } => println!(
            "blob refused by the robot profile: joint {}: velocity limit {} urad/s above the robot's {} urad/s (error code {})",
            joint,
            micro(limit),
            micro(max),
            code
        ),
        ProfileError::OutOfRange {
            joint,
            time_s,
            position,
            min,
            max,
            tolerance,
        } => println!(
            "blob refused by the robot profile: joint {} at t = {} ms: mean at {} urad, outside [{}, {}] urad by more than {} urad (error code {})",
            joint,
            micro(time_s / 1000.0),
            micro(position),
            micro(min),
            micro(max),
            micro(tolerance),
            code
        ),
        ProfileError::TooFast {
            joint,
            time_s,
            speed,
            max,
        } => println!(
            "blob refused by the robot profile: joint {} at t = {} ms: mean at {} urad/s, above the robot's {} urad/s (error code {})",
            joint,
            micro(time_s / 1000.0),
            micro(speed),
            micro(max),
            code
        ),
    }
    process::exit(EXIT_BLOB_REJECTED + i32::from(code))
}

/// Wait for the next tick; returns the number of ticks raised so far.
fn wait_for_tick(served: u32) -> u32 {
    loop {
        // Interrupts are masked while checking, so a tick cannot slip in between the check and the
        // WFI; WFI still wakes on the pending SysTick, which runs once the mask is lifted.
        let raised = cortex_m::interrupt::free(|_| {
            let raised = RAISED.load(Ordering::Acquire);
            if raised == served {
                cortex_m::asm::wfi();
            }
            raised
        });
        if raised != served {
            return raised;
        }
    }
}

#[entry]
fn main() -> ! {
    let mut sink = QemuSink {
        digest: Fnv1a64::new(),
        seen: 0,
    };
    let skill = match blob::decode::<JOINTS, BASIS>(BLOB) {
        Ok(s) => s,
        Err(e) => reject(&mut sink, e),
    };
    let mut replay = match Replay::new(&skill, &PROFILE) {
        Ok(r) => r,
        Err(e) => refuse(&mut sink, e),
    };
    println!(
        "skill blob ok: {} bytes, {} ticks of {} us, SysTick reload {} at {} Hz",
        BLOB.len(),
        replay.ticks(),
        PROFILE.tick_us,
        RELOAD,
        CORE_CLOCK_HZ
    );

    let Some(mut core) = cortex_m::Peripherals::take() else {
        println!("core peripherals already taken");
        process::exit(2)
    };
    core.SYST.set_clock_source(SystClkSource::Core);
    core.SYST.set_reload(RELOAD);
    core.SYST.clear_current();
    core.SYST.enable_interrupt();
    core.SYST.enable_counter();

    let mut served = 0u32;
    let mut overruns = 0u32;
    // SysTick counts (one per core clock cycle) spent in `Replay::tick` over the movement.
    let mut busy_counts = 0u64;
    let mut held = 0u32;
    let mut movement_digest = None;
    // The most ticks raised and not yet served at a wake-up: 1 when every tick is served in its
    // own period, more if missed ticks were ever served back to back.
    let mut backlog = 0u32;
    loop {
        let raised = wait_for_tick(served);
        backlog = backlog.max(raised.wrapping_sub(served));
        served = served.wrapping_add(1);
        let before = SYST::get_current();
        let next = replay.tick();
        if let Some(cycles) = INJECTED_TICK_WORK
            && INJECTED_TICK_WORK_AT.is_none_or(|at| at == served)
        {
            cortex_m::asm::delay(cycles);
        }
        let after = SYST::get_current();
        match next {
            Some(sp) => {
                // SysTick counts down from `RELOAD` to 0; at most one wrap when the work is shorter
                // than a period (an overrun makes this figure meaningless, and is reported instead).
                let counts = if before >= after {
                    before - after
                } else {
                    before + (RELOAD + 1) - after
                };
                busy_counts += u64::from(counts);
                sink.setpoint(&sp);
            }
            None => {
                if movement_digest.is_none() {
                    movement_digest = Some(sink.digest.digest());
                }
                sink.setpoint(&replay.hold());
                held += 1;
            }
        }
        // Every tick raised while this tick's work ran is a missed period, an overrun. None is
        // served late: `served` catches up, so the next setpoint waits for the next tick (the
        // movement is delayed by the missed periods, not squeezed into them).
        let now = RAISED.load(Ordering::Acquire);
        let missed = now.wrapping_sub(raised);
        if missed > 0 {
            overruns = overruns.saturating_add(missed);
            served = now;
            if overruns > OVERRUN_BUDGET {
                core.SYST.disable_interrupt();
                core.SYST.disable_counter();
                sink.safe_hold();
                println!(
                    "watchdog: {} tick overruns by tick {} (budget {}): safe hold",
                    overruns, served, OVERRUN_BUDGET
                );
                process::exit(EXIT_WATCHDOG)
            }
        }
        if held >= HOLD_TICKS && replay.at_rest() {
            break;
        }
    }
    core.SYST.disable_interrupt();
    core.SYST.disable_counter();
    println!(
        "ticks: {}, held the final setpoint for {} ticks (braked to rest), overruns: {}, largest \
         backlog: {} tick{}",
        replay.ticks(),
        held,
        overruns,
        backlog,
        if backlog == 1 { "" } else { "s" }
    );
    // Under QEMU with `-icount shift=0` one instruction takes 1 ns, so this is instructions per tick.
    let ns =
        busy_counts * 1_000_000_000 / u64::from(CORE_CLOCK_HZ) / u64::from(replay.ticks().max(1));
    println!("tick work: {ns} ns per tick on average");
    println!(
        "digest: {:016x}",
        movement_digest.unwrap_or(sink.digest.digest())
    );
    process::exit(0)
}
