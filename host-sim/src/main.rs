//! The `reprise` command-line program. Each subcommand lives in `reprise_sim::cmd::<name>`.

use clap::{Parser, Subcommand};
use reprise_sim::cmd;

#[derive(Debug, Parser)]
#[command(
    name = "reprise",
    version,
    about = "Experience reuse with probabilistic movement primitives"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Learn one dataset-A target with full, partial transfer and the baseline, on built-in defaults.
    Demo(cmd::demo::Args),
    /// Learn a new skill with REPS from a transferred initial distribution.
    Learn(cmd::learn::Args),
    /// Skills from demonstrations (`skill fit`), what a skill file holds (`skill show`).
    Skill(cmd::skill::Args),
    /// A library folder that grows (`library add`, `library list`).
    Library(cmd::library::Args),
    /// Lifelong learning, measured: a growing library against the baseline.
    Lifelong(cmd::lifelong::Args),
    /// Learning driven by another process: samples out, returns in, JSON lines on stdin/stdout.
    Serve(cmd::serve::Args),
    /// The paper's evaluation protocol (and `sweep merge`).
    Sweep(cmd::sweep::Args),
    /// Benchmarks (`bench rollout`).
    Bench(cmd::bench::Args),
    /// Figures and tables of the datasets (and the reward calibration).
    Figures(cmd::figures::Args),
    /// Export a skill JSON file to the firmware's binary blob.
    Export(cmd::export::Args),
    /// Replay a blob on the host with the firmware's code and print its digest.
    Replay(cmd::replay::Args),
}

fn main() -> std::process::ExitCode {
    // refused arguments exit with 1, as every refused input does (README); help and version with 0
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            let _ = e.print();
            return std::process::ExitCode::FAILURE;
        }
    };
    let result = match cli.command {
        Command::Demo(a) => cmd::demo::run(a),
        Command::Learn(a) => cmd::learn::run(a),
        Command::Skill(a) => cmd::skill::run(a),
        Command::Library(a) => cmd::library::run(a),
        Command::Lifelong(a) => cmd::lifelong::run(a),
        Command::Serve(a) => cmd::serve::run(a),
        Command::Sweep(a) => cmd::sweep::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Figures(a) => cmd::figures::run(a),
        Command::Export(a) => cmd::export::run(a),
        Command::Replay(a) => cmd::replay::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // standard output's reader has gone (`| head`): quietly, as SIGPIPE would end the program
        Err(e) if cmd::is_broken_pipe(&e) => std::process::ExitCode::from(141),
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
