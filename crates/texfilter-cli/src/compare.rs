//! `texfilter compare` (stub: to be written).

use anyhow::Result;
use clap::Args;

#[derive(Args, Debug)]
pub struct CompareArgs {}

pub fn run(_a: CompareArgs) -> Result<()> {
    anyhow::bail!("texfilter compare is not written yet")
}
