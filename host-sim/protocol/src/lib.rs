//! Learning driven by another process: the ask/tell protocol of `reprise serve`, JSON lines over a
//! byte stream (the server's stdin and stdout). Reprise sends samples; the client — a robot's
//! driver, a simulator in Python — evaluates them and answers their returns. `docs/api.md` is the
//! client's reference, with a transcript.
//!
//! ```text
//! server                                   client
//! hello {needs_init, dimension, ...}  -->
//!                                     <--  init {mean, cov, joints, ...}   (only if needs_init)
//!                                     <--  ask {}                          (otherwise)
//! ask {iteration, final, samples, mean} -->
//!                                     <--  tell {iteration, returns, mean_return}
//! ask {iteration + 1, ...}            -->  ... and after the final tell:
//! done {final_return, skill, ...}     -->  (the server exits)
//! ```
//!
//! Every client message gets exactly one reply: `init` → `ask` (or `done`), `ask` → `ask` (the
//! pending one, the same samples however often asked) or `done`, `tell` → the next `ask` or
//! `done`, `stop` → `stopped`; a message that is refused gets `error` naming what is wrong and
//! changes nothing. End of input ends the server, as `stop` does.
//!
//! **Resumable from either side.** The learner's state is checkpointed (`DIR/checkpoint.json`) after
//! every accepted tell, before the reply. A restarted client sends `ask` (or its `init` again, which
//! is accepted when it is the run's own) and gets the pending iteration's samples, bit for bit the
//! ones sent before; a restarted server with the same arguments and folder resumes from the
//! checkpoint. What a run is — its settings, where its initial distribution came from, the skill's
//! shape — is `DIR/serve.json`, written at its start; a server started on a folder of another run
//! refuses it.
//!
//! **Shapes.** The learner is `Learner<D>`; a server whose initial distribution is known at start
//! (a skill file, a dataset target) has its `D`, and one that takes the client's `init` picks `D`
//! from it among `1..=`[`MAX_DIMENSION`]. The session itself sees the learner through a trait
//! object with the shape erased, so only the learner is compiled once per `D`.
//!
//! **Modules**, each re-exported here: `message` (the schema of both sides), `parse` (a client's
//! line, every field checked), `wire` (JSON lines over a byte stream), `session` (the loop over a
//! learner of erased shape), `spec` (`serve.json`, a restart's check), `start` (the `hello`, the
//! shape, resuming). Uses point one way: `start` → `session` → (`wire`, `parse`, `spec`) →
//! `message`.
//!
//! **May use:** `reprise_learn` (the learner, its state), `reprise_files::io` (atomic writes, skill files of
//! any shape), `serde_json`.

mod message;
mod parse;
mod session;
mod spec;
mod start;
#[cfg(test)]
mod tests;
mod wire;

pub use message::{DescriptorCheck, Encoding, InitCheck, InitMsg, Outcome};
pub use spec::RunSpec;
pub use start::{serve, serve_client_init};
pub use wire::Wire;

/// The `protocol` field of `hello` and `serve.json`.
pub const PROTOCOL: &str = "reprise-asktell";
/// The protocol version.
pub const VERSION: u32 = 1;
/// The largest number of weights a client's `init` may have (the learner's dispatch,
/// [`reprise_learn::dimensions!`]).
pub use reprise_learn::dispatch::MAX_DIMENSION;
/// The longest line read; a longer one is refused (and skipped).
pub const MAX_LINE_BYTES: usize = 16 << 20;

/// What a served run writes into its folder.
pub const RUN_FILES: [&str; 4] = ["serve.json", "checkpoint.json", "skill.json", "curve.csv"];
