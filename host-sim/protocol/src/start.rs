//! Starting a served run: the `hello`, the shape `D` fixed at start ([`serve`]) or chosen from the
//! client's `init` ([`serve_client_init`]), and resuming from the folder's checkpoint.
//!
//! **May use:** [`super::message`], [`super::wire`], [`super::session`], [`super::spec`],
//! `reprise_learn`, [`reprise_files::io::skill_shapes`].

use super::message::{ClientMsg, InitCheck, InitMsg, Outcome, ServerMsg};
use super::parse::parse;
use super::session::{Engine, Next, Session, engine, refuse};
use super::spec::{RunSpec, check_folder};
use super::wire::Wire;
use super::{MAX_DIMENSION, PROTOCOL, VERSION};
use anyhow::{Context, Result, anyhow, ensure};
use nalgebra::{SMatrix, SVector};
use reprise_core::TransferInit;
use reprise_learn::checkpoint::State;
use reprise_learn::learner::Learner;
use std::path::Path;

fn hello(wire: &mut Wire<'_>, spec: &RunSpec, state: Option<&State>, finished: bool) -> Result<()> {
    let encoding = wire.encoding;
    wire.send(&ServerMsg::Hello {
        protocol: PROTOCOL,
        version: VERSION,
        needs_init: state.is_none(),
        dimension: spec.dimension,
        samples: spec.config.samples,
        iterations: spec.config.iterations,
        iterations_done: state.map_or(0, |s| s.records.len()),
        finished,
        encoding,
    })
}

fn start(
    dir: &Path,
    spec: RunSpec,
    learner: Box<dyn Engine>,
    wire: &mut Wire<'_>,
) -> Result<Outcome> {
    let mut session = Session::open(dir, spec, learner)?;
    let finished = session.learner.is_finished();
    let done = session.learner.iterations_done();
    wire.log(&format!(
        "reprise serve: {} in {}{}",
        session.spec.config,
        dir.display(),
        if finished {
            ", finished".to_string()
        } else if done > 0 {
            format!(", resuming at iteration {done}")
        } else {
            String::new()
        }
    ));
    hello(wire, &session.spec, Some(session.learner.state()), finished)?;
    session.run(wire)
}

/// Serve a run whose initial distribution `init` is known (a skill file, a transfer): `spec.shape`
/// and `spec.dimension = D` must be set. Resumes the checkpoint in `dir` when there is one.
///
/// # Errors
/// A folder of another run, an unreadable or edited checkpoint, an unwritable folder, or a broken
/// output stream. Refused messages are not errors: they are answered and the server goes on.
pub fn serve<const D: usize>(
    dir: &Path,
    spec: RunSpec,
    init: &TransferInit<f64, D>,
    wire: &mut Wire<'_>,
) -> Result<Outcome> {
    ensure!(
        spec.dimension == Some(D) && spec.shape.is_some_and(|s| s.weights() == D),
        "serve: the run's shape does not have {D} weights"
    );
    check_folder(dir, &spec)?;
    let learner = engine::<D>(dir, &spec, Some(init))?;
    start(dir, spec, learner, wire)
}

/// Serve a run whose initial distribution the client sends (`init`), with `spec.source` =
/// `client`. A folder that already holds the run resumes without `init`. An `init` that `check`
/// refuses is answered with `error` and changes nothing.
///
/// # Errors
/// As [`serve`].
pub fn serve_client_init(
    dir: &Path,
    spec: RunSpec,
    wire: &mut Wire<'_>,
    check: InitCheck<'_>,
) -> Result<Outcome> {
    ensure!(
        spec.client_init(),
        "serve: the run's source is not `client`"
    );
    if let Some(old) = check_folder(dir, &spec)?
        && old.dimension.is_some()
        && dir.join("checkpoint.json").exists()
    {
        return start_from_client(dir, old, None, wire)?;
    }
    wire.log(&format!(
        "reprise serve: {} in {}, waiting for the client's init",
        spec.config,
        dir.display()
    ));
    hello(wire, &spec, None, false)?;
    let mut buf = Vec::new();
    loop {
        let Some(line) = wire.read_line(&mut buf)? else {
            return Ok(Outcome::EndOfInput);
        };
        let msg = match line.and_then(|l| {
            if l.trim().is_empty() {
                Ok(None)
            } else {
                parse(&l).map(Some)
            }
        }) {
            Ok(Some(m)) => m,
            Ok(None) => continue,
            Err(e) => {
                refuse(wire, &e, None)?;
                continue;
            }
        };
        match msg {
            ClientMsg::Init(init) => {
                let full = match complete(&spec, &init).and_then(|full| {
                    check(&init).context("init")?;
                    Ok(full)
                }) {
                    Ok(full) => full,
                    Err(e) => {
                        refuse(wire, &e, None)?;
                        continue;
                    }
                };
                match start_from_client(dir, full, Some(&init), wire)? {
                    Ok(o) => return Ok(o),
                    Err(e) => refuse(wire, &e, None)?,
                }
            }
            ClientMsg::Stop => {
                wire.send(&ServerMsg::Stopped { pending: None })?;
                return Ok(Outcome::Stopped);
            }
            ClientMsg::Ask | ClientMsg::Tell { .. } => refuse(
                wire,
                &anyhow!("no initial distribution yet: send init first"),
                None,
            )?,
        }
    }
}

/// The spec completed by the client's `init`, after checking the init's shapes.
fn complete(spec: &RunSpec, init: &InitMsg) -> Result<RunSpec> {
    let d = init.mean.len();
    ensure!(
        (1..=MAX_DIMENSION).contains(&d),
        "init: `mean` has {d} entries; this server takes 1 to {MAX_DIMENSION} weights"
    );
    ensure!(
        init.cov.len() == d,
        "init: `cov` has {} rows, expected {d}",
        init.cov.len()
    );
    for (r, row) in init.cov.iter().enumerate() {
        ensure!(
            row.len() == d,
            "init: `cov[{r}]` has {} entries, expected {d}",
            row.len()
        );
    }
    init.shape.validate(d).context("init")?;
    Ok(RunSpec {
        shape: Some(init.shape),
        dimension: Some(d),
        ..spec.clone()
    })
}

/// The learner for a client's init (or the checkpoint), or why the init is refused.
enum Started {
    /// The learner refuses the init (asymmetric, not positive definite): answer it, wait for another.
    Refused(anyhow::Error),
    /// The learner of the run.
    Engine(Box<dyn Engine>),
}

fn client_engine<const D: usize>(
    dir: &Path,
    spec: &RunSpec,
    init: Option<&InitMsg>,
) -> Result<Started> {
    let Some(init) = init else {
        return engine::<D>(dir, spec, None).map(Started::Engine);
    };
    let typed = TransferInit {
        mean: SVector::<f64, D>::from_iterator(init.mean.iter().copied()),
        cov: SMatrix::<f64, D, D>::from_fn(|r, c| init.cov[r][c]),
    };
    if let Err(e) = Learner::new(&typed, spec.config, "") {
        return Ok(Started::Refused(e.context("init")));
    }
    engine::<D>(dir, spec, Some(&typed)).map(Started::Engine)
}

/// Serve the run of a client's `init` (or resume it, without one).
fn start_from_client(
    dir: &Path,
    spec: RunSpec,
    init: Option<&InitMsg>,
    wire: &mut Wire<'_>,
) -> Result<Result<Outcome, anyhow::Error>> {
    let d = spec.dimension.unwrap_or(0);
    let learner = match dispatch(d, dir, &spec, init)? {
        Started::Engine(l) => l,
        Started::Refused(e) => return Ok(Err(e)),
    };
    let Some(init) = init else {
        return start(dir, spec, learner, wire).map(Ok);
    };
    let mut session = Session::open(dir, spec, learner)?;
    wire.log(&format!(
        "reprise serve: init of {d} weights accepted; {} in {}",
        session.spec.config,
        dir.display()
    ));
    // the reply to init: the pending ask
    match session.handle(ClientMsg::Init(init.clone()), wire) {
        Ok(Next::Finish(o)) => return Ok(Ok(o)),
        Ok(Next::Continue) => {}
        Err(e) => refuse(wire, &e, session.pending())?,
    }
    session.run(wire).map(Ok)
}

/// The learner of `d` weights: one instance of `Learner<D>` per supported `D`.
fn dispatch(d: usize, dir: &Path, spec: &RunSpec, init: Option<&InitMsg>) -> Result<Started> {
    reprise_learn::dimensions!(d, client_engine(dir, spec, init)).unwrap_or_else(|| {
        Err(anyhow!(
            "{d} weights: this server takes 1 to {MAX_DIMENSION}"
        ))
    })
}
