//! The core's CMA-ES update against pycma's: the same samples and returns, pycma's strategy
//! parameters, one update (and, in one case, two), the new mean, step size, paths and covariance
//! compared to 1e-10 relative. The reference file comes from pycma 4.6.0 by
//! `python3 core/tests/data/pycma_step.py > core/tests/data/pycma_step.txt` (its docstring states the
//! options); when `cma` is installed, the second test regenerates it and checks that it is unchanged.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use nalgebra::{SMatrix, SVector};
use reprise_core::cmaes::{CmaEs, CmaParams};
use std::collections::HashMap;

const REFERENCE: &str = include_str!("data/pycma_step.txt");
const TOLERANCE: f64 = 1e-10;

/// One case of the reference file: its header and its named rows, in order.
struct Case {
    name: String,
    n: usize,
    lambda: usize,
    rows: Vec<(String, Vec<f64>)>,
}

fn cases(text: &str) -> Vec<Case> {
    let mut out: Vec<Case> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let mut words = line.split_whitespace();
        let key = words.next().unwrap().to_string();
        if key == "case" {
            let name = words.next().unwrap().to_string();
            let n = words.next().unwrap().parse().unwrap();
            let lambda = words.next().unwrap().parse().unwrap();
            out.push(Case {
                name,
                n,
                lambda,
                rows: Vec::new(),
            });
        } else {
            let values = words.map(|w| w.parse::<f64>().unwrap()).collect();
            out.last_mut().unwrap().rows.push((key, values));
        }
    }
    out
}

/// `max |a - b| / max |b|`.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / scale
}

fn raw_weight(lambda: usize, r: usize) -> f64 {
    ((lambda as f64 + 1.0) / 2.0).ln() - (r as f64 + 1.0).ln()
}

/// Runs one case in `D` dimensions; returns the largest relative difference per quantity.
fn check<const D: usize>(case: &Case) -> HashMap<&'static str, f64> {
    let row = |key: &str, skip: usize| -> &Vec<f64> {
        &case
            .rows
            .iter()
            .filter(|(k, _)| k == key)
            .nth(skip)
            .unwrap_or_else(|| panic!("{}: no row {key} #{skip}", case.name))
            .1
    };
    let lambda = case.lambda;
    let p = row("params", 0);
    let w = row("weights", 0);
    let mu = w.iter().filter(|&&x| x > 0.0).count();
    let params = CmaParams {
        n: D,
        lambda,
        mu,
        mu_eff: p[5],
        positive_scale: w[0] / raw_weight(lambda, 0),
        negative_scale: w[lambda - 1] / raw_weight(lambda, lambda - 1),
        c_s: p[0],
        d_s: p[1],
        c_c: p[2],
        c_1: p[3],
        c_mu: p[4],
        chi_n: p[6],
    };
    // pycma's weights are the tutorial's form: one scale for the positive, one for the negative
    for (r, &pw) in w.iter().enumerate() {
        assert!(
            (params.weight(r) - pw).abs() <= 1e-14 * pw.abs().max(1e-3),
            "{}: weight {r}: {} against pycma's {pw}",
            case.name,
            params.weight(r)
        );
    }
    let mut es = CmaEs::<D> {
        mean: SVector::from_column_slice(row("m0", 0)),
        sigma: row("sigma0", 0)[0],
        c: SMatrix::from_row_slice(row("c0", 0)),
        p_s: SVector::zeros(),
        p_c: SVector::zeros(),
        generation: 0,
    };
    let tells = case.rows.iter().filter(|(k, _)| k == "samples").count();
    let mut worst = HashMap::new();
    for t in 0..tells {
        let xs: Vec<SVector<f64, D>> = row("samples", t)
            .chunks(D)
            .map(SVector::from_column_slice)
            .collect();
        es.update(&xs, row("returns", t), &params).unwrap();
        let c: Vec<f64> = es.c.transpose().iter().copied().collect(); // row-major
        for (name, ours, theirs) in [
            ("mean", es.mean.as_slice(), row("mean", t).as_slice()),
            ("sigma", &[es.sigma][..], row("sigma", t).as_slice()),
            ("p_s", es.p_s.as_slice(), row("ps", t).as_slice()),
            ("p_c", es.p_c.as_slice(), row("pc", t).as_slice()),
            ("C", c.as_slice(), row("c", t).as_slice()),
        ] {
            let e = relative(ours, theirs);
            let slot = worst.entry(name).or_insert(0.0f64);
            *slot = slot.max(e);
        }
    }
    worst
}

#[test]
fn one_update_equals_pycma() {
    let cases = cases(REFERENCE);
    assert_eq!(cases.len(), 5, "the reference file's cases");
    for case in &cases {
        let worst = match case.n {
            3 => check::<3>(case),
            8 => check::<8>(case),
            18 => check::<18>(case),
            30 => check::<30>(case),
            n => panic!("no dimension {n} in this test"),
        };
        eprintln!("{}: {worst:?}", case.name);
        for (name, e) in worst {
            assert!(
                e <= TOLERANCE,
                "{}: {name} differs from pycma's by {e:e} (relative)",
                case.name
            );
        }
    }
}

/// The reference file is what pycma computes today (skipped, saying so, without `cma`).
#[test]
fn the_reference_is_pycmas_output() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pycma_step.py");
    let out = match std::process::Command::new("python3").arg(script).output() {
        Ok(out) if out.status.success() => out,
        _ => {
            eprintln!("skipped: python3 with cma (pycma) is not installed");
            return;
        }
    };
    let text = String::from_utf8(out.stdout).unwrap();
    if !text.starts_with("# pycma 4.6.0 ") {
        eprintln!("skipped: another pycma version ({:?})", text.lines().next());
        return;
    }
    assert!(
        text == REFERENCE,
        "pycma's output differs from core/tests/data/pycma_step.txt"
    );
}
