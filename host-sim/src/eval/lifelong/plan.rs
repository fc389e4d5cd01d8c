//! A lifelong plan ([`Plan`]): the orders in which the tasks arrive ([`Order`], seeded or given),
//! the learner's settings, and `lifelong.json`, the plan a folder holds.
//!
//! **May use:** [`crate::eval::experiment`] (defaults), [`crate::sim::dataset`].

use crate::eval::experiment::{self, Init};
use crate::learn::Algorithm;
use crate::sim::dataset::Dataset;
use anyhow::{Context, Result, bail, ensure};
use reprise_core::Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The tasks of a dataset.
pub const TASKS: usize = 10;

/// One order: the delivered skills and the tasks learned after them, in order.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Order {
    /// The tasks whose (demonstrated) skills the library starts with.
    pub start: Vec<usize>,
    /// The other tasks, in the order they are learned.
    pub tasks: Vec<usize>,
}

/// Everything that defines a lifelong measurement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Datasets (`"A"`, `"B"`).
    pub datasets: Vec<String>,
    /// The orders, the same for every dataset.
    pub orders: Vec<Order>,
    /// How the lifelong runs transfer (`partial` or `full`).
    pub init: String,
    /// Source skills of each lifelong run.
    pub k: usize,
    /// REPS iterations of every run.
    pub iterations: usize,
    /// Samples per iteration.
    pub samples: usize,
    /// The learner of every run (REPS, the paper's, leaves `lifelong.json` as it was).
    #[serde(default, skip_serializing_if = "Algorithm::is_reps")]
    pub learner: Algorithm,
}

/// `n` orders from the PCG32 stream `(seed, 0)`: each draws a start set of `start_size` tasks
/// (unless `start` is given) and a random sequence of the remaining tasks.
///
/// # Errors
/// A start set outside 1-10, with repeats, or leaving no task to learn.
pub fn seeded_orders(
    n: usize,
    start_size: usize,
    start: Option<&[usize]>,
    seed: u64,
) -> Result<Vec<Order>> {
    let mut rng = Rng::with_stream(seed, 0);
    let shuffled = |mut v: Vec<usize>, rng: &mut Rng| {
        for i in (1..v.len()).rev() {
            let j = (rng.uniform() * (i + 1) as f64) as usize;
            v.swap(i, j.min(i));
        }
        v
    };
    (0..n)
        .map(|_| {
            let all: Vec<usize> = (1..=TASKS).collect();
            let start = match start {
                Some(s) => s.to_vec(),
                None => {
                    ensure!(
                        (1..TASKS).contains(&start_size),
                        "--start-size {start_size} must be between 1 and {}",
                        TASKS - 1
                    );
                    let mut s = shuffled(all.clone(), &mut rng);
                    s.truncate(start_size);
                    s.sort_unstable();
                    s
                }
            };
            let rest: Vec<usize> = all.into_iter().filter(|t| !start.contains(t)).collect();
            let order = Order {
                start,
                tasks: shuffled(rest, &mut rng),
            };
            order.validate()?;
            Ok(order)
        })
        .collect()
}

impl Order {
    /// Start and tasks are disjoint task ids of 1-10, together at most all ten, at least one of
    /// each.
    ///
    /// # Errors
    /// Naming the argument.
    pub fn validate(&self) -> Result<()> {
        ensure!(!self.start.is_empty(), "--start names no task");
        ensure!(!self.tasks.is_empty(), "--order names no task to learn");
        let mut seen = [false; TASKS + 1];
        for (&t, what) in self
            .start
            .iter()
            .map(|t| (t, "--start"))
            .chain(self.tasks.iter().map(|t| (t, "--order")))
        {
            ensure!(
                (1..=TASKS).contains(&t),
                "{what} names task {t}, outside 1-{TASKS}"
            );
            ensure!(
                !seen[t],
                "task {t} appears twice in --start and --order: each task is delivered or learned once"
            );
            seen[t] = true;
        }
        Ok(())
    }

    pub(super) fn start_label(&self) -> String {
        let mut s = self.start.clone();
        s.sort_unstable();
        s.iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("-")
    }
}

impl Plan {
    /// Check the plan; every error names the argument.
    ///
    /// # Errors
    /// Unknown datasets or initialisation, bad orders, bounds of k, iterations and samples.
    pub fn validate(&self) -> Result<()> {
        ensure!(!self.datasets.is_empty(), "--dataset names no dataset");
        for d in &self.datasets {
            d.parse::<Dataset>()?;
        }
        self.init()?;
        ensure!(!self.orders.is_empty(), "no order to learn");
        for (i, o) in self.orders.iter().enumerate() {
            o.validate()?;
            // an order drawn twice would count twice in the mean over the orders
            if let Some(j) = self.orders[..i].iter().position(|p| p == o) {
                bail!(
                    "orders {} and {} are the same (start {:?}, tasks {:?}): it would count \
                     twice in the mean over the orders; draw fewer (--orders) or with another \
                     --seed",
                    j + 1,
                    i + 1,
                    o.start,
                    o.tasks
                );
            }
        }
        ensure!(
            (1..=crate::LIBRARY_CAPACITY).contains(&self.k),
            "--k {} must be between 1 and {}",
            self.k,
            crate::LIBRARY_CAPACITY
        );
        let smallest = self.orders.iter().map(|o| o.start.len()).min().unwrap_or(0);
        ensure!(
            self.k <= smallest,
            "--k {} is larger than the smallest start library ({smallest} skills)",
            self.k
        );
        experiment::check_run_size(self.iterations, self.samples)
    }

    pub(super) fn init(&self) -> Result<Init> {
        Init::transfer_named(&self.init).with_context(|| {
            format!(
                "--init {:?}: lifelong learning transfers with {}",
                self.init,
                Init::transfers_named(" or ")
            )
        })
    }
}

pub(super) fn write_plan(out: &Path, plan: &Plan) -> Result<()> {
    let path = out.join("lifelong.json");
    if path.exists() {
        let text = crate::io::read_capped(&path, 1 << 20, "lifelong plan")?;
        let old: Plan = serde_json::from_str(&text)
            .with_context(|| format!("{} is malformed", path.display()))?;
        ensure!(
            &old == plan,
            "{} holds a lifelong measurement of another plan ({}); use another --out",
            out.display(),
            describe(&old)
        );
        return Ok(());
    }
    let mut text = serde_json::to_string_pretty(plan).context("cannot serialise the plan")?;
    text.push('\n');
    crate::io::atomic::write(&path, text.as_bytes())
}

/// A plan in words.
pub fn describe(plan: &Plan) -> String {
    let orders: Vec<String> = plan
        .orders
        .iter()
        .map(|o| format!("start {:?} then {:?}", o.start, o.tasks))
        .collect();
    format!(
        "datasets {}, {} transfer k = {}, {} iterations x {} samples, orders: {}",
        plan.datasets.join(" "),
        plan.init,
        plan.k,
        plan.iterations,
        plan.samples,
        orders.join("; ")
    )
}
