//! `reprise replay` (being built).

/// Arguments of `reprise replay`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `reprise replay`.
///
/// # Errors
/// Always, until the command lands.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("reprise replay is not built yet")
}
