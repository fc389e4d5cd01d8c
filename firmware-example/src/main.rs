//! Reprise firmware example: replays a learned skill at the 4 ms control tick on a Cortex-M4F.
//!
//! Runs on QEMU's `mps2-an386` machine (see `.cargo/config.toml`); `cargo xtask qemu` builds and runs
//! it and compares its digest with `reprise replay --digest` on the same blob.
//!
//! 1. Decode and verify the embedded blob ([`reprise_core::blob::decode`]). On failure: hold the safe
//!    posture ([`SetpointSink::safe_hold`]: every joint stays where it is, zero velocity, the movement
//!    never starts), print `blob rejected: <error> (error code <c>)` and exit with status `10 + c`.
//! 2. Configure SysTick from [`CORE_CLOCK_HZ`] and the blob's tick period: one exception per tick.
//! 3. Every tick: evaluate the next setpoint ([`Replay::tick`], clamped to the limits) and hand it to the
//!    output trait; under QEMU the [`QemuSink`] folds it into the FNV-1a digest and prints every
//!    [`PRINT_EVERY`]-th setpoint. A tick that fires while the previous tick's work is still running is
//!    an overrun: counted, reported at the end.
//! 4. After the last tick: hold the final setpoint ([`Replay::hold`]) for [`HOLD_TICKS`] more ticks (a
//!    real controller holds it until told otherwise), then print `digest: <hex>` (the movement's ticks
//!    only, as the host computes it) as the last line and exit 0.
//!
//! The blob is `skill.bin` beside `Cargo.toml`, embedded with `include_bytes!` by way of `build.rs`,
//! which takes another file when `REPRISE_BLOB` is set at build time.
#![no_std]
#![no_main]

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use reprise_core::blob::{self, BlobError};
use reprise_core::{Fnv1a64, Replay, Setpoint, SetpointSink};
use semihosting::{println, process};

/// The core clock that drives SysTick (`SystClkSource::Core`): QEMU's mps2-an386 models the board's
/// 25 MHz SYSCLK. Every timing of the firmware derives from this one constant and the blob's tick.
pub const CORE_CLOCK_HZ: u32 = 25_000_000;
/// Joints this firmware drives (the blob must match).
pub const JOINTS: usize = 3;
/// Basis functions per joint (the blob must match).
pub const BASIS: usize = 6;
/// Ticks to hold the final setpoint before exiting under QEMU (100 ms at 4 ms).
pub const HOLD_TICKS: u32 = 25;
/// Print every n-th setpoint over semihosting.
pub const PRINT_EVERY: u32 = 250;
/// Exit status on a rejected blob: this plus [`BlobError::code`].
pub const EXIT_BLOB_REJECTED: i32 = 10;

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
            let [p0, p1, p2] = sp.position.map(micro);
            let [v0, v1, v2] = sp.velocity.map(micro);
            println!(
                "tick {}: q = [{}, {}, {}] urad, qd = [{}, {}, {}] urad/s",
                self.seen, p0, p1, p2, v0, v1, v2
            );
        }
    }

    fn safe_hold(&mut self) {
        println!("safe posture: holding every joint at its current position, zero velocity");
    }
}

/// `x * 1e6`, rounded to an integer (saturating).
fn micro(x: f32) -> i32 {
    let m = x * 1e6;
    (if m < 0.0 { m - 0.5 } else { m + 0.5 }) as i32
}

/// SysTick reload value for a tick of `tick_us` microseconds, if it fits the 24-bit counter.
fn reload_for(tick_us: u16) -> Option<u32> {
    let cycles = u64::from(CORE_CLOCK_HZ) * u64::from(tick_us) / 1_000_000;
    let reload = u32::try_from(cycles.checked_sub(1)?).ok()?;
    (reload > 0 && reload < (1 << 24)).then_some(reload)
}

fn reject(sink: &mut QemuSink, err: BlobError) -> ! {
    sink.safe_hold();
    println!("blob rejected: {} (error code {})", err, err.code());
    process::exit(EXIT_BLOB_REJECTED + i32::from(err.code()))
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
    let Some(reload) = reload_for(skill.tick_us()) else {
        println!("tick of {} us does not fit SysTick", skill.tick_us());
        sink.safe_hold();
        process::exit(EXIT_BLOB_REJECTED)
    };
    let mut replay = Replay::new(&skill);
    println!(
        "skill blob ok: {} bytes, {} ticks of {} us, SysTick reload {} at {} Hz",
        BLOB.len(),
        replay.ticks(),
        skill.tick_us(),
        reload,
        CORE_CLOCK_HZ
    );

    let Some(mut core) = cortex_m::Peripherals::take() else {
        println!("core peripherals already taken");
        process::exit(2)
    };
    core.SYST.set_clock_source(SystClkSource::Core);
    core.SYST.set_reload(reload);
    core.SYST.clear_current();
    core.SYST.enable_interrupt();
    core.SYST.enable_counter();

    let mut served = 0u32;
    let mut overruns = 0u32;
    // SysTick counts (one per core clock cycle) spent in `Replay::tick` over the movement.
    let mut busy_counts = 0u64;
    let mut held = 0u32;
    let mut movement_digest = None;
    loop {
        let raised = wait_for_tick(served);
        served = served.wrapping_add(1);
        let before = SYST::get_current();
        let next = replay.tick();
        let after = SYST::get_current();
        match next {
            Some(sp) => {
                // SysTick counts down from `reload` to 0; at most one wrap, as the work is shorter than a
                // period.
                let counts = if before >= after {
                    before - after
                } else {
                    before + (reload + 1) - after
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
        // A tick raised while this tick's work ran is an overrun (it is served late, next).
        if RAISED.load(Ordering::Acquire) != raised {
            overruns += 1;
        }
        if held >= HOLD_TICKS {
            break;
        }
    }
    core.SYST.disable_interrupt();
    core.SYST.disable_counter();
    println!(
        "ticks: {}, held final setpoint for {} ticks, overruns: {}",
        replay.ticks(),
        held,
        overruns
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
