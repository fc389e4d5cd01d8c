//! The core's fixed-size ProMP behind a trait object, one instance per supported shape
//! ([`reprise_robot::by_shape!`]: 1 to 8 joints, 4 to 16 basis functions per joint). Plain Rust on
//! flat `f64` slices, no Python: the binding in [`crate::promp`] checks every argument first, and
//! every error here is a message, never a panic.

use nalgebra::{SMatrix, SVector};
use reprise_core::blob::encoded_len;
use reprise_core::promp::{evaluate, fit_weights};
use reprise_core::{Basis, CovarianceEstimator, ProMp, Replay, Rng, SkillBlob};
use reprise_robot::Robot;

/// A ProMP of a shape known at run time.
pub trait Shaped: Send + Sync {
    /// Joints `J`.
    fn joints(&self) -> usize;
    /// Basis functions per joint `B`.
    fn basis_len(&self) -> usize;
    /// Basis width (phase units).
    fn width(&self) -> f64;
    /// Movement duration (s).
    fn duration(&self) -> f64;
    /// Observation variance.
    fn obs_var(&self) -> f64;
    /// The basis centres.
    fn centres(&self) -> Vec<f64>;
    /// Weight mean, `D` values.
    fn mean(&self) -> Vec<f64>;
    /// Weight covariance, `D x D` row-major.
    fn cov(&self) -> Vec<f64>;
    /// `psi(z)` and `d psi / dt` (per second), `B` each.
    fn psi(&self, z: f64) -> (Vec<f64>, Vec<f64>);
    /// Positions and velocities (`J` each, appended) of the weights `w` (`D`) at phase `z`.
    fn eval(&self, w: &[f64], z: f64, pos: &mut Vec<f64>, vel: &mut Vec<f64>);
    /// Per joint variance of the positions (`Phi^T Sigma Phi + sigma_y^2`) or velocities
    /// (`dPhi^T Sigma dPhi`) at phase `z`, `J` values appended.
    fn var(&self, z: f64, velocity: bool, out: &mut Vec<f64>);
    /// The `J x J` position covariance at `z` (the core's `variance_at`), appended row-major.
    fn cov_at(&self, z: f64, out: &mut Vec<f64>);
    /// Ridge weights of one demonstration (`N x J` row-major, even phases).
    fn fit_one(&self, demo: &[f64], ridge: f64) -> Result<Vec<f64>, String>;
    /// The ProMP conditioned on the positions `y` (`J`) with covariance `y_cov` (`J x J`) at `z`.
    fn condition(
        &self,
        z: f64,
        y: &[f64],
        y_cov: &[f64],
        floor: f64,
    ) -> Result<Box<dyn Shaped>, String>;
    /// The same basis with another weight distribution.
    fn with_distribution(&self, mean: &[f64], cov: &[f64]) -> Result<Box<dyn Shaped>, String>;
    /// The same basis fitted to `demos` (each `N_i x J` row-major).
    fn fit(
        &self,
        demos: &[Vec<f64>],
        ridge: f64,
        estimator: &CovarianceEstimator<f64>,
    ) -> Result<Box<dyn Shaped>, String>;
    /// `n` weight samples (`n x D` row-major) drawn from `rng` in order.
    fn sample(&self, n: usize, rng: &mut Rng) -> Result<Vec<f64>, String>;
    /// The firmware blob of the mean for the robot file `robot` (read from `path`).
    fn blob(&self, robot: &Robot, path: &str) -> Result<Vec<u8>, String>;
    /// An initial search distribution `(mean D, cov D x D row-major)` transferred from the library
    /// of skills `(means[i], covs[i])` of this shape, with this basis ([`crate::transfer`]).
    fn transfer(
        &self,
        means: &[Vec<f64>],
        covs: &[Vec<f64>],
        start: &crate::transfer::Start,
    ) -> Result<(Vec<f64>, Vec<f64>), String>;
}

/// A new ProMP of shape `J x B` (`D = J B`): `mean` and `cov` default to zeros and the identity,
/// `width` to the core's default (the centre spacing).
///
/// # Errors
/// A basis, mean, covariance or observation variance that the core refuses, named.
pub fn new_shape<const J: usize, const B: usize, const D: usize>(
    width: Option<f64>,
    duration: f64,
    obs_var: f64,
) -> Result<Box<dyn Shaped>, String> {
    let basis = match width {
        Some(w) => Basis::<f64, B>::new(w, duration),
        None => Basis::<f64, B>::with_default_width(duration),
    }
    .map_err(|e| format!("basis: {e}"))?;
    let promp = ProMp::<f64, J, B, D>::new(basis, SVector::zeros(), SMatrix::identity(), obs_var)
        .map_err(|e| format!("obs_var: {e}"))?;
    Ok(Box::new(Fixed(promp)))
}

struct Fixed<const J: usize, const B: usize, const D: usize>(ProMp<f64, J, B, D>);

impl<const J: usize, const B: usize, const D: usize> Fixed<J, B, D> {
    fn demo(rows: &[f64]) -> Vec<SVector<f64, J>> {
        rows.chunks_exact(J)
            .map(SVector::<f64, J>::from_column_slice)
            .collect()
    }
}

impl<const J: usize, const B: usize, const D: usize> Shaped for Fixed<J, B, D> {
    fn joints(&self) -> usize {
        J
    }
    fn basis_len(&self) -> usize {
        B
    }
    fn width(&self) -> f64 {
        self.0.basis().width()
    }
    fn duration(&self) -> f64 {
        self.0.basis().duration()
    }
    fn obs_var(&self) -> f64 {
        self.0.obs_var()
    }
    fn centres(&self) -> Vec<f64> {
        self.0.basis().centres().to_vec()
    }
    fn mean(&self) -> Vec<f64> {
        self.0.mean().iter().copied().collect()
    }
    fn cov(&self) -> Vec<f64> {
        // nalgebra is column-major; the covariance is symmetric, but keep the order honest
        self.0.cov().transpose().iter().copied().collect()
    }
    fn psi(&self, z: f64) -> (Vec<f64>, Vec<f64>) {
        let (p, d) = self.0.basis().eval(z);
        (p.to_vec(), d.to_vec())
    }
    fn eval(&self, w: &[f64], z: f64, pos: &mut Vec<f64>, vel: &mut Vec<f64>) {
        let w = SVector::<f64, D>::from_column_slice(w);
        let s = evaluate::<f64, J, B, D>(self.0.basis(), &w, z);
        pos.extend(s.position.iter());
        vel.extend(s.velocity.iter());
    }
    fn var(&self, z: f64, velocity: bool, out: &mut Vec<f64>) {
        if !velocity {
            let v = self.0.variance_at(z);
            out.extend((0..J).map(|j| v[(j, j)]));
            return;
        }
        let (_, dpsi) = self.0.basis().eval(z);
        let cov = self.0.cov();
        for j in 0..J {
            let mut s = 0.0;
            for a in 0..B {
                let mut row = 0.0;
                for b in 0..B {
                    row += cov[(j * B + a, j * B + b)] * dpsi[b];
                }
                s += dpsi[a] * row;
            }
            out.push(s);
        }
    }
    fn cov_at(&self, z: f64, out: &mut Vec<f64>) {
        out.extend(self.0.variance_at(z).transpose().iter());
    }
    fn fit_one(&self, demo: &[f64], ridge: f64) -> Result<Vec<f64>, String> {
        let rows = Self::demo(demo);
        fit_weights::<f64, J, B, D>(self.0.basis(), &rows, ridge)
            .map(|w| w.iter().copied().collect())
            .map_err(|e| e.to_string())
    }
    fn condition(
        &self,
        z: f64,
        y: &[f64],
        y_cov: &[f64],
        floor: f64,
    ) -> Result<Box<dyn Shaped>, String> {
        let mut p = self.0.clone();
        let y = SVector::<f64, J>::from_column_slice(y);
        let y_cov = SMatrix::<f64, J, J>::from_row_slice(y_cov);
        p.condition(z, &y, &y_cov, floor)
            .map_err(|e| e.to_string())?;
        Ok(Box::new(Fixed(p)))
    }
    fn with_distribution(&self, mean: &[f64], cov: &[f64]) -> Result<Box<dyn Shaped>, String> {
        let p = ProMp::<f64, J, B, D>::new(
            *self.0.basis(),
            SVector::from_column_slice(mean),
            SMatrix::from_row_slice(cov),
            self.0.obs_var(),
        )
        .map_err(|e| e.to_string())?;
        Ok(Box::new(Fixed(p)))
    }
    fn fit(
        &self,
        demos: &[Vec<f64>],
        ridge: f64,
        estimator: &CovarianceEstimator<f64>,
    ) -> Result<Box<dyn Shaped>, String> {
        let rows: Vec<Vec<SVector<f64, J>>> = demos.iter().map(|d| Self::demo(d)).collect();
        let slices: Vec<&[SVector<f64, J>]> = rows.iter().map(Vec::as_slice).collect();
        let p = ProMp::<f64, J, B, D>::fit(
            *self.0.basis(),
            &slices,
            ridge,
            estimator,
            self.0.obs_var(),
        )
        .map_err(|e| e.to_string())?;
        Ok(Box::new(Fixed(p)))
    }
    fn sample(&self, n: usize, rng: &mut Rng) -> Result<Vec<f64>, String> {
        let dist = self.0.sampler().map_err(|e| e.to_string())?;
        let mut out = Vec::with_capacity(n * D);
        for _ in 0..n {
            out.extend(dist.sample(rng).iter());
        }
        Ok(out)
    }
    fn blob(&self, robot: &Robot, path: &str) -> Result<Vec<u8>, String> {
        let profile = robot
            .profile::<J>(path)
            .map_err(|e| e.to_string())?
            .to_f32();
        let tick_s = f64::from(robot.tick_us) * 1e-6;
        let ticks = self.0.basis().duration() / tick_s;
        if (ticks - ticks.round()).abs() > 1e-9 || !(1.0..=65535.0).contains(&ticks.round()) {
            return Err(format!(
                "the movement lasts {} s, not a whole number (1-65535) of the robot's {} s ticks",
                self.0.basis().duration(),
                tick_s
            ));
        }
        let mut weights = [[0.0f32; B]; J];
        for (j, row) in weights.iter_mut().enumerate() {
            for (b, w) in row.iter_mut().enumerate() {
                *w = self.0.mean()[j * B + b] as f32;
            }
        }
        let blob = SkillBlob::<J, B>::new(
            self.0.basis().width() as f32,
            robot.tick_us,
            ticks.round() as u16,
            profile.position_limits,
            profile.max_speed,
            weights,
        )
        .map_err(|e| format!("the mean does not fit the firmware blob: {e}"))?;
        Replay::new(&blob, &profile).map_err(|e| {
            format!(
                "the mean movement exceeds the robot {path} (error code {}): {e}",
                e.code()
            )
        })?;
        let mut out = vec![0u8; encoded_len(J, B)];
        let n = blob.encode(&mut out).map_err(|e| e.to_string())?;
        out.truncate(n);
        Ok(out)
    }
    fn transfer(
        &self,
        means: &[Vec<f64>],
        covs: &[Vec<f64>],
        start: &crate::transfer::Start,
    ) -> Result<(Vec<f64>, Vec<f64>), String> {
        crate::transfer::start::<J, B, D>(self.0.basis(), means, covs, start)
    }
}
