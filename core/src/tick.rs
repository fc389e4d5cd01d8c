//! The per-tick replay of a skill blob: the code a joint controller runs every control period,
//! on the host (`reprise replay`) and on the Cortex-M4F firmware alike.
//!
//! Tick `k = 0, 1, …, N - 1` commands the mean movement at phase `z = (k + 1) / N`, the state to reach
//! at the end of that tick (the convention of the host simulation, `reprise_sim::sim::rollout`), clamped to
//! the blob's limits. After the last tick (`z = 1`) the controller holds the last position with zero
//! velocity ([`Replay::hold`]); before the first, it holds the clamped start `z = 0`.
//!
//! # The maths
//!
//! With centres `c_b = b Δ`, `Δ = 1 / (B - 1)`, and width `h` (see [`crate::basis`]), expand the
//! Gaussian's exponent: `-(z - c_b)^2 / (2h^2) = -z^2 / (2h^2) + b z Δ / h^2 - c_b^2 / (2h^2)`. The first
//! term is common to every `b` and cancels in the normalisation `psi_b = b_b / sum_k b_k`, so
//!
//! ```text
//! psi_b(z) = K_b q^b / S(q),   q = exp(z Δ / h^2),   K_b = exp(-c_b^2 / (2 h^2)),   S(q) = sum_b K_b q^b
//! ```
//!
//! and every weighted sum over the basis is a polynomial of degree `B - 1` in `q`, evaluated by Horner's
//! rule (`B - 1` multiplies and adds). Positions are `p_j = P_j(q) / S(q)` with
//! `P_j(q) = sum_b K_b w_jb q^b`. For velocities, the quotient rule of [`crate::basis`] with
//! `a_b = (c_b - z) / h^2` gives, after the `z` terms cancel,
//!
//! ```text
//! dp_j/dt = (1 / (T h^2)) (U_j(q) / S(q) - C(q) p_j),   U_j(q) = sum_b K_b c_b w_jb q^b,
//! C(q) = sum_b K_b c_b q^b / S(q)                       (the psi-weighted mean centre)
//! ```
//!
//! (the factor `1 / (T h^2)` is folded into the coefficients of `U_j` and `C S` once).
//!
//! At uniformly spaced phases `q` obeys the exact recurrence `q_{n+1} = q_n rho`, `rho = exp(Δ / (N h^2))`:
//! one multiply per tick instead of `B` exponentials. The recurrence's `f32` rounding drifts by about
//! one ulp per tick, so every [`RESEED`] ticks `q` is recomputed exactly, `q_n = exp(n Δ / (N h^2))`
//! with `n = k + 1`,
//! with one libm `expf` (amortised: a few instructions per tick). A tick thus costs one multiply for
//! `q`, `2 + 2J` polynomials of `B - 1` multiply-adds, one division and the clamps: measured by
//! `cargo xtask icount`, bounded against an `f64` direct evaluation by the tests (docs/firmware.md).
//!
//! `MIN_WIDTH` in [`crate::blob`] keeps `q^(B-1) <= exp(1/h^2)` and every intermediate inside the
//! `f32` range, and `S(q) >= K_0 = 1`, so the division never fails.
//!
//! # Determinism
//! Only `+ - * /`, comparisons and libm's `expf` (bit-identical between x86-64 and the Cortex-M4F)
//! are used, never `mul_add`; rustc does not contract `a * b + c` into a fused multiply-add on its own,
//! so host and firmware produce the same bits. The [`Fnv1a64`] digest of the setpoint stream checks it.

use crate::blob::SkillBlob;

/// Ticks between two exact recomputations of the recurrence variable `q` (see the module docs).
pub const RESEED: u16 = 32;

/// One tick's command for `J` joints: positions (rad) and velocities (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint<const J: usize> {
    /// Joint positions (rad).
    pub position: [f32; J],
    /// Joint velocities (rad/s), the velocity feed-forward.
    pub velocity: [f32; J],
}

/// What a joint controller implements to receive the replay's output.
///
/// A real controller forwards [`SetpointSink::setpoint`] to its position loops (with the velocity as
/// feed-forward); the firmware under QEMU folds the setpoints into a digest ([`Fnv1a64`]).
pub trait SetpointSink<const J: usize> {
    /// Command one tick's (clamped) setpoint.
    fn setpoint(&mut self, setpoint: &Setpoint<J>);

    /// No valid skill is available: hold the safe posture. A real controller keeps every joint at its
    /// currently measured position with zero velocity (brakes engaged where it has them) and never
    /// starts the movement. The default does nothing, for sinks without actuators.
    fn safe_hold(&mut self) {}
}

/// FNV-1a (64 bit) over the little-endian bit patterns of every setpoint, tick by tick: the `J`
/// positions, then the `J` velocities. Offset basis `0xcbf29ce484222325`, prime `0x100000001b3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fnv1a64 {
    state: u64,
    count: u32,
}

impl Default for Fnv1a64 {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv1a64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    /// The empty digest.
    pub const fn new() -> Self {
        Self {
            state: Self::OFFSET,
            count: 0,
        }
    }

    /// Fold raw bytes.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.state ^= u64::from(b);
            self.state = self.state.wrapping_mul(Self::PRIME);
        }
    }

    /// The digest so far.
    pub const fn digest(&self) -> u64 {
        self.state
    }

    /// Setpoints folded so far.
    pub const fn count(&self) -> u32 {
        self.count
    }
}

impl<const J: usize> SetpointSink<J> for Fnv1a64 {
    fn setpoint(&mut self, sp: &Setpoint<J>) {
        for x in sp.position.iter().chain(&sp.velocity) {
            self.write(&x.to_bits().to_le_bytes());
        }
        self.count = self.count.wrapping_add(1);
    }
}

/// One power's coefficients of the `2 + 2J` polynomials in `q` (see the module docs), packed densely
/// into groups of four lanes: lane `0` is `S` (`K_b`), lane `1` is `C S` (`K_b c_b`), lanes `2 + 2j`
/// and `3 + 2j` are `P_j` (`K_b w_jb`) and `U_j` (`K_b c_b w_jb`). Horner's rule runs over the first
/// [`GROUPS`]`(J)` groups only; `J` groups always have room (`4J >= 2 + 2J`). Groups of four let the
/// compiler use 4-wide vector instructions on hosts that have them; on the Cortex-M4F they are plain
/// scalar code, with no wasted lanes beyond the last group's padding.
type Lanes<const J: usize> = [[f32; 4]; J];

/// Lane groups in use for `J` joints: `ceil((2 + 2J) / 4)`.
const fn groups(joints: usize) -> usize {
    (2 + 2 * joints).div_ceil(4)
}

/// Horner's rule from the highest power down, all `2 + 2J` polynomials side by side. Not inlined: the
/// result leaves through memory, which is what lets the compiler see the four-lane groups as vectors.
#[inline(never)]
fn horner<const J: usize, const B: usize>(coef: &[Lanes<J>; B], q: f32) -> Lanes<J> {
    let (top, rest) = coef.split_first().unwrap_or((&[[0.0; 4]; J], &[]));
    let mut acc = *top;
    for c in rest {
        for (ga, gc) in acc.iter_mut().zip(c).take(groups(J)) {
            for (a, k) in ga.iter_mut().zip(gc) {
                *a = *a * q + *k;
            }
        }
    }
    acc
}

/// Lane `l` of `lanes` (0 beyond the end).
fn lane<const J: usize>(lanes: &Lanes<J>, l: usize) -> f32 {
    lanes
        .get(l / 4)
        .and_then(|g| g.get(l % 4))
        .copied()
        .unwrap_or(0.0)
}

/// Set lane `l` of `lanes` (ignored beyond the end).
fn set_lane<const J: usize>(lanes: &mut Lanes<J>, l: usize, x: f32) {
    if let Some(slot) = lanes.get_mut(l / 4).and_then(|g| g.get_mut(l % 4)) {
        *slot = x;
    }
}

/// The replay state machine of one skill blob: `J` joints, `B` basis functions per joint.
#[derive(Debug, Clone)]
pub struct Replay<const J: usize, const B: usize> {
    /// The coefficients of power `b` of the `2 + 2J` polynomials, highest power first.
    coef: [Lanes<J>; B],
    /// `Δ / (N h^2)`: `q_n = exp(n alpha)`.
    alpha: f32,
    /// `exp(alpha)`.
    rho: f32,
    position_limits: [[f32; 2]; J],
    velocity_limits: [f32; J],
    ticks: u16,
    next: u16,
    q: f32,
    /// `q` of the last evaluated tick (1, i.e. `z = 0`, before the first).
    last_q: f32,
}

impl<const J: usize, const B: usize> Replay<J, B> {
    /// Precompute the coefficients of `blob` (`B + 1` `expf` calls, once).
    pub fn new(blob: &SkillBlob<J, B>) -> Self {
        let h = blob.width();
        let inv_h2 = 1.0 / (h * h);
        let last = (B - 1) as f32;
        let spacing = 1.0 / last;
        // The velocity's factor 1 / (T h^2) is folded into the `C S` and `U_j` coefficients.
        let vel_scale = inv_h2 / blob.duration_s();
        let mut coef: [Lanes<J>; B] = [[[0.0; 4]; J]; B];
        // Highest power first: the order in which Horner's rule consumes them.
        for (b, lanes) in coef.iter_mut().rev().enumerate() {
            let c = b as f32 / last;
            let k = libm::expf(-(c * c) * inv_h2 * 0.5);
            set_lane(lanes, 0, k);
            set_lane(lanes, 1, vel_scale * k * c);
            for j in 0..J {
                let w = blob
                    .weights()
                    .get(j)
                    .and_then(|row| row.get(b))
                    .copied()
                    .unwrap_or(0.0);
                set_lane(lanes, 2 + 2 * j, k * w);
                set_lane(lanes, 3 + 2 * j, vel_scale * k * c * w);
            }
        }
        let alpha = spacing * inv_h2 / f32::from(blob.ticks());
        Self {
            coef,
            alpha,
            rho: libm::expf(alpha),
            position_limits: *blob.position_limits(),
            velocity_limits: *blob.velocity_limits(),
            ticks: blob.ticks(),
            next: 0,
            q: 1.0,
            last_q: 1.0,
        }
    }

    /// Ticks `N` of the movement.
    pub fn ticks(&self) -> u16 {
        self.ticks
    }

    /// The index of the next tick (`N` once the movement is over).
    pub fn next_tick(&self) -> u16 {
        self.next
    }

    /// `true` once every tick has been evaluated.
    pub fn finished(&self) -> bool {
        self.next >= self.ticks
    }

    /// The unclamped mean setpoint of the next tick, advancing the replay; `None` after the last tick.
    pub fn tick_unclamped(&mut self) -> Option<Setpoint<J>> {
        if self.next >= self.ticks {
            return None;
        }
        if self.next.is_multiple_of(RESEED) {
            self.q = libm::expf(f32::from(self.next + 1) * self.alpha);
        }
        let q = self.q;
        let out = self.evaluate(q);
        self.last_q = q;
        self.q = q * self.rho;
        self.next += 1;
        Some(out)
    }

    /// The unclamped setpoint at `q = exp(z Δ / h^2)` (see the module docs).
    fn evaluate(&self, q: f32) -> Setpoint<J> {
        // Horner's rule from the highest power down, all 2 + 2J polynomials side by side.
        let acc = horner(&self.coef, q);
        let inv = 1.0 / lane(&acc, 0);
        let centre = lane(&acc, 1) * inv;
        let mut out = Setpoint {
            position: [0.0; J],
            velocity: [0.0; J],
        };
        for (j, (pos, vel)) in out
            .position
            .iter_mut()
            .zip(out.velocity.iter_mut())
            .enumerate()
        {
            let (pj, uj) = (lane(&acc, 2 + 2 * j), lane(&acc, 3 + 2 * j));
            *pos = pj * inv;
            *vel = uj * inv - centre * *pos;
        }
        out
    }

    /// The clamped setpoint of the next tick, advancing the replay; `None` after the last tick
    /// (then command [`Replay::hold`]).
    ///
    /// Positions are clamped to `[min_j, max_j]`; at a clamped limit a velocity pointing further out
    /// becomes 0; velocities are then clamped to `[-vmax_j, vmax_j]`.
    pub fn tick(&mut self) -> Option<Setpoint<J>> {
        let sp = self.tick_unclamped()?;
        Some(self.clamp(sp))
    }

    fn clamp(&self, mut sp: Setpoint<J>) -> Setpoint<J> {
        for (((p, v), lim), vmax) in sp
            .position
            .iter_mut()
            .zip(sp.velocity.iter_mut())
            .zip(&self.position_limits)
            .zip(&self.velocity_limits)
        {
            // Plain comparisons (not f32::max/min, whose NaN rules cost instructions): the replay's
            // values are finite by construction.
            if *p < lim[0] {
                *p = lim[0];
                *v = if *v < 0.0 { 0.0 } else { *v };
            } else if *p > lim[1] {
                *p = lim[1];
                *v = if *v > 0.0 { 0.0 } else { *v };
            }
            *v = if *v > *vmax {
                *vmax
            } else if *v < -*vmax {
                -*vmax
            } else {
                *v
            };
        }
        sp
    }

    /// The setpoint to hold when there is no tick to evaluate: the last commanded position (before
    /// the first tick, the clamped start) with zero velocity. Recomputed, so it costs one evaluation.
    pub fn hold(&self) -> Setpoint<J> {
        Setpoint {
            position: self.clamp(self.evaluate(self.last_q)).position,
            velocity: [0.0; J],
        }
    }

    /// Run every remaining tick into `sink`; returns the number of ticks run.
    pub fn run<S: SetpointSink<J>>(&mut self, sink: &mut S) -> u32 {
        let mut n = 0;
        while let Some(sp) = self.tick() {
            sink.setpoint(&sp);
            n += 1;
        }
        n
    }
}

/// The digest of a whole replay of `blob` (what `reprise replay --digest` and the firmware print).
pub fn digest<const J: usize, const B: usize>(blob: &SkillBlob<J, B>) -> u64 {
    let mut sink = Fnv1a64::new();
    Replay::new(blob).run(&mut sink);
    sink.digest()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Basis, promp};
    use nalgebra::SVector;
    use proptest::prelude::*;

    /// Largest |error| of positions and velocities against the f64 direct evaluation, and the peak
    /// speed of the exact movement.
    fn max_error(w64: &[[f64; 6]; 3], width: f64) -> (f64, f64, f64) {
        let mut w32 = [[0.0f32; 6]; 3];
        let mut flat = SVector::<f64, 18>::zeros();
        for j in 0..3 {
            for b in 0..6 {
                w32[j][b] = w64[j][b] as f32;
                flat[j * 6 + b] = w64[j][b];
            }
        }
        let blob =
            SkillBlob::<3, 6>::new(width as f32, 4000, 1250, [[-1e3, 1e3]; 3], [1e3; 3], w32)
                .unwrap();
        let basis = Basis::<f64, 6>::new(f64::from(width as f32), 5.0).unwrap();
        let mut r = Replay::new(&blob);
        let (mut ep, mut ev, mut peak) = (0.0f64, 0.0f64, 0.0f64);
        for n in 0..1250 {
            let sp = r.tick_unclamped().unwrap();
            let exact = promp::evaluate::<f64, 3, 6, 18>(&basis, &flat, (n + 1) as f64 / 1250.0);
            for j in 0..3 {
                ep = ep.max((f64::from(sp.position[j]) - exact.position[j]).abs());
                ev = ev.max((f64::from(sp.velocity[j]) - exact.velocity[j]).abs());
                peak = peak.max(exact.velocity[j].abs());
            }
        }
        assert!(r.tick_unclamped().is_none());
        (ep, ev, peak)
    }

    #[test]
    fn within_1e5_rad_of_f64_for_a_typical_skill() {
        let w = [
            [0.0, 0.4, 0.9, 1.2, 1.0, 0.8],
            [0.0, -0.3, -0.8, -1.1, -1.3, -1.2],
            [0.0, 0.2, -0.2, 0.5, 0.9, 1.4],
        ];
        let (ep, ev, _) = max_error(&w, 0.2);
        std::eprintln!("max |error| vs f64: position {ep:e} rad, velocity {ev:e} rad/s");
        assert!(ep < 1e-5, "position error {ep:e}");
        assert!(ev < 1e-5, "velocity error {ev:e}");
    }

    #[test]
    fn clamps_and_holds() {
        let blob =
            SkillBlob::<1, 2>::new(0.5, 1000, 10, [[-0.5, 0.5]], [0.1], [[0.0, 2.0]]).unwrap();
        let mut r = Replay::new(&blob);
        // Start: z = 0, weights 0 and 2 with width 0.5: psi_0 = 1 / (1 + exp(-2)).
        let start = 2.0 * (-2.0f32).exp() / (1.0 + (-2.0f32).exp());
        assert!((r.hold().position[0] - start).abs() < 1e-6);
        assert_eq!(r.hold().velocity, [0.0]);
        let mut n = 0;
        while let Some(sp) = r.tick() {
            assert!(sp.position[0] <= 0.5 && sp.velocity[0].abs() <= 0.1);
            n += 1;
        }
        assert_eq!(n, 10);
        assert_eq!(r.hold().position, [0.5]);
        assert_eq!(r.hold().velocity, [0.0]);
        assert!(r.tick().is_none());
    }

    #[test]
    fn fnv1a_golden() {
        // FNV-1a 64 of "a" (reference value of the algorithm's authors).
        let mut h = Fnv1a64::new();
        h.write(b"a");
        assert_eq!(h.digest(), 0xaf63_dc4c_8601_ec8c);
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 64,
            rng_seed: proptest::test_runner::RngSeed::Fixed(5),
            ..ProptestConfig::default()
        })]
        /// Positions within 1e-5 rad whatever the weights; velocities within 1e-5 relative to the
        /// movement's peak speed (at least 1 rad/s): for wild random weights (neighbouring weights
        /// 4 rad apart, peak speeds of several rad/s) the `U / S - C p` difference loses a few bits.
        #[test]
        fn within_1e5_rad_of_f64_for_random_skills(
            w in proptest::array::uniform3(proptest::array::uniform6(-2.5f64..2.5)),
            width in 0.15f64..0.4,
        ) {
            let (ep, ev, peak) = max_error(&w, width);
            prop_assert!(ep < 1e-5, "position error {:e}", ep);
            prop_assert!(ev < 1e-5 * peak.max(1.0), "velocity error {:e}, peak speed {:e}", ev, peak);
        }
    }
}
