//! `reprise sweep` (being built).

/// Arguments of `reprise sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `reprise sweep`.
///
/// # Errors
/// Always, until the command lands.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("reprise sweep is not built yet")
}
