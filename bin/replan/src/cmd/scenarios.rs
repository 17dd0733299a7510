//! `replan scenarios`: the accepted scenarios of a range of episode seeds, written as a scenario
//! set (TOML) that `replan eval --scenario-set` evaluates exactly.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use replan_eval::write_atomic;
use replan_run::draw_scenario_set;

use super::Common;
use super::env_args::EnvArgs;
use super::threads::env_pool;
use crate::failure::{bad_input, job_error, setting_error};
use crate::output::{print_text, progress};

#[derive(Debug, Args)]
pub struct ScenariosArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// First episode seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Number of episode seeds (--seed to --seed + episodes - 1).
    #[arg(long, default_value_t = replan_run::DEFAULT_EPISODES)]
    pub episodes: u64,
    /// The scenario set file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite an existing --out file.
    #[arg(long)]
    pub force: bool,
}

pub fn run(a: ScenariosArgs, common: &Common) -> Result<()> {
    replan_run::check_set_range(a.seed, a.episodes).map_err(job_error)?;
    if a.out.exists() && !a.force {
        return Err(bad_input(format!(
            "--out {}: file exists (pass --force to overwrite it)",
            a.out.display()
        )));
    }
    // The scenario file's map unless --map is given (a contradiction is an error).
    let spec = a.env.layer()?.finish();
    let rng = spec.rng;
    let resolved = spec.resolve_named().map_err(setting_error)?;
    let (map, scenario, env) = (&resolved.map, &resolved.scenario, &resolved.config);
    let seeds = replan_run::seed_range(a.seed, a.episodes);
    let pool = env_pool(common.threads)?;
    let bar = progress(a.episodes, "scenarios", common.quiet);
    let set = draw_scenario_set(
        env,
        scenario,
        resolved.layer.clone(),
        map.source.clone(),
        &seeds,
        &pool,
        &|| bar.inc(1),
    )?;
    bar.finish_and_clear();
    let text = replan_run::set_file_text(&set).map_err(job_error)?;
    write_atomic(&a.out, text.as_bytes())?;
    print_text(&format!(
        "{} scenarios of map {} (seeds {}..={}, rng {rng}) in {}",
        set.episodes.len(),
        map.label,
        a.seed,
        a.seed + (a.episodes - 1),
        a.out.display()
    ))
}
