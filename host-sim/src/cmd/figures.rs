//! `reprise figures`: the pictures of the two datasets and the reward calibration.
//!
//! - `reprise figures [--out DIR]` writes `dataset-a.svg` and `dataset-b.svg` into `DIR` (default
//!   `docs/figures`): for each dataset's ten library skills, the executed cylinder trajectory (the task
//!   descriptor, dark), the intended path (dashed), the tool-point trajectory (light) and the arm's
//!   start pose of task 1, over the grey half-disc of reach (like the paper's Figure 1). It then prints
//!   the reward calibration and writes it to `DIR/reward-calibration.json`.
//! - `reprise figures calibrate [--json]` only recomputes and prints the calibration, with the
//!   recorded constants of [`crate::sim::reward::CALIBRATED`] for comparison (non-zero exit if they differ).

use crate::eval::figure;
use crate::plot::{self, Polyline, Workspace};
use crate::sim::dataset::{self, Dataset};
use crate::sim::reward::{self, Calibration, Reward};
use crate::sim::rollout::Scene;
use crate::sim::scene::{OBJECT_RADIUS, REACH};
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};

/// Arguments of `reprise figures`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: Option<What>,
    /// Output folder of the pictures.
    #[arg(long, default_value = "docs/figures")]
    out: PathBuf,
}

#[derive(Debug, clap::Subcommand)]
enum What {
    /// Recompute the reward calibration (a, b per dataset) and compare it with the recorded one.
    Calibrate {
        /// Print one JSON object as the last line.
        #[arg(long)]
        json: bool,
    },
}

/// Run `reprise figures`.
///
/// # Errors
/// When the library cannot be built, a file cannot be written, or (for `calibrate`) the recomputed
/// constants differ from the recorded ones.
pub fn run(args: Args) -> Result<()> {
    match args.what {
        Some(What::Calibrate { json }) => calibrate(json),
        None => {
            std::fs::create_dir_all(&args.out)
                .with_context(|| format!("cannot create {}", args.out.display()))?;
            for d in Dataset::ALL {
                let path = args.out.join(format!("dataset-{}.svg", d.slug()));
                dataset_figure(d, &path)?;
                say!("wrote {}", path.display())?;
            }
            let cals = calibrations()?;
            print_calibrations(&cals)?;
            let path = args.out.join("reward-calibration.json");
            let text = serde_json::to_string_pretty(&calibration_json(&cals))?;
            crate::io::atomic::write(&path, format!("{text}\n").as_bytes())?;
            say!("wrote {}", path.display())?;
            Ok(())
        }
    }
}

/// Draw the ten tasks of a dataset to `path`.
///
/// # Errors
/// When the library cannot be built or the file cannot be written.
pub fn dataset_figure(dataset: Dataset, path: &Path) -> Result<()> {
    let lib = dataset::library_ref(dataset)?;
    let scene = Scene::new(dataset);
    let means: Vec<_> = lib.iter().map(|s| *s.promp.mean()).collect();
    let rollouts = scene.rollout_batch(&means);
    let mut ws = Workspace {
        title: format!(
            "Dataset {dataset}: ten pushing tasks (dark: cylinder, dashed: intended, light: end effector)"
        ),
        reach: REACH,
        view: Some([[-0.75, 0.75], [-0.05, 1.1]]),
        ..Workspace::default()
    };
    for (i, (task, r)) in dataset::tasks(dataset).iter().zip(&rollouts).enumerate() {
        let col = plot::PALETTE[i % plot::PALETTE.len()];
        let intended: Vec<[f64; 2]> = task.intended_descriptor(dataset).to_vec();
        let tool = r.effector_per_tick();
        ws.lines
            .push(Polyline::new(tool, col).width(1).opacity(0.45));
        ws.lines
            .push(Polyline::new(intended, col).width(1).dashed());
        ws.lines.push(Polyline::new(r.object.clone(), col).width(3));
        if let Some(end) = r.object.last() {
            ws.labels
                .push(([end[0] + 0.012, end[1] + 0.012], task.id.to_string(), col));
        }
    }
    if let Some(w) = means.first() {
        let (q0, _) = scene.targets(w, 0.0);
        ws.arms.push(figure::arm(&q0, [40, 40, 40]));
    }
    ws.circles
        .push((dataset.object_start(), OBJECT_RADIUS, [0, 0, 0]));
    let svg = plot::workspace_svg(&[ws], 1, (900, 720))?;
    crate::io::atomic::write(path, svg.as_bytes())
}

fn calibrations() -> Result<Vec<Calibration>> {
    Dataset::ALL
        .iter()
        .map(|d| reward::calibration_means(*d))
        .collect()
}

fn print_calibrations(cals: &[Calibration]) -> Result<()> {
    say!(
        "reward calibration (mean a*r_T = 1.5 * mean b*r_p, mean cost 1 on the calibration batch):"
    )?;
    for c in cals {
        let rec = Reward::for_dataset(c.dataset);
        say!(
            "  dataset {}: mean r_T = {:.6} m, mean r_p = {:.6} m over {} pairs ({} rollouts, {} failed) -> a = {:?}, b = {:?} (recorded a = {:?}, b = {:?})",
            c.dataset,
            c.mean_task,
            c.mean_push,
            c.pairs,
            c.rollouts,
            c.failed,
            c.reward.a,
            c.reward.b,
            rec.a,
            rec.b
        )?;
    }
    Ok(())
}

fn calibration_json(cals: &[Calibration]) -> serde_json::Value {
    serde_json::Value::Array(
        cals.iter()
            .map(|c| {
                serde_json::json!({
                    "dataset": c.dataset.to_string(),
                    "a": c.reward.a,
                    "b": c.reward.b,
                    "mean_task_term": c.mean_task,
                    "mean_push_term": c.mean_push,
                    "pairs": c.pairs,
                    "rollouts": c.rollouts,
                    "failed": c.failed,
                })
            })
            .collect(),
    )
}

fn calibrate(json: bool) -> Result<()> {
    let cals = calibrations()?;
    print_calibrations(&cals)?;
    if json {
        say!("{}", calibration_json(&cals))?;
    }
    let stale: Vec<String> = cals
        .iter()
        .filter(|c| {
            let rec = Reward::for_dataset(c.dataset);
            rel(rec.a, c.reward.a) > 1e-9 || rel(rec.b, c.reward.b) > 1e-9
        })
        .map(|c| c.dataset.to_string())
        .collect();
    if !stale.is_empty() {
        bail!(
            "the recorded constants of dataset(s) {} are stale: copy the values above into reward::CALIBRATED",
            stale.join(", ")
        );
    }
    Ok(())
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}
