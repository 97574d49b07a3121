//! `texfilter demo` (stub: to be written).

use anyhow::Result;
use clap::Args;

#[derive(Args, Debug)]
pub struct DemoArgs {}

pub fn run(_a: DemoArgs) -> Result<()> {
    anyhow::bail!("texfilter demo is not written yet")
}
