//! `reprise export` (being built).

/// Arguments of `reprise export`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `reprise export`.
///
/// # Errors
/// Always, until the command lands.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("reprise export is not built yet")
}
