use super::cli::ViewArgs;
pub fn run(_args: &ViewArgs) -> anyhow::Result<()> { anyhow::bail!("viewer: work in progress") }
