//! `reprise learn` (being built).

/// Arguments of `reprise learn`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `reprise learn`.
///
/// # Errors
/// Always, until the command lands.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("reprise learn is not built yet")
}
