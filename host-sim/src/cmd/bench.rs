//! `reprise bench` (being built).

/// Arguments of `reprise bench`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `reprise bench`.
///
/// # Errors
/// Always, until the command lands.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("reprise bench is not built yet")
}
