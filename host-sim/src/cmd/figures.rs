//! `reprise figures` (being built).

/// Arguments of `reprise figures`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `reprise figures`.
///
/// # Errors
/// Always, until the command lands.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("reprise figures is not built yet")
}
