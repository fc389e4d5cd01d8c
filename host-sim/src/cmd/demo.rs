//! `reprise demo` (being built).

/// Arguments of `reprise demo`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `reprise demo`.
///
/// # Errors
/// Always, until the command lands.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("reprise demo is not built yet")
}
