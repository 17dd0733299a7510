//! Drawing the accepted scenarios of a range of episode seeds into a [`ScenarioSet`]
//! (`replan scenarios`), in parallel and in seed order.

use std::sync::Arc;

use nav_agents::{
    MAX_SET_BYTES, MAX_SET_EPISODES, MapRef, Scenario, ScenarioSet, SetEpisode, map_fingerprint,
};
use nav_world::StaticLayer;
use rayon::prelude::*;
use replan_pomdp::{EnvConfig, EnvError, ReplanEnv};

use crate::eval_job::check_seed_range;
use crate::job::JobError;

/// Checks the seed range of `replan scenarios`: a seed range of an evaluation
/// ([`check_seed_range`]) that a set file can hold ([`MAX_SET_EPISODES`]).
///
/// # Errors
/// [`JobError::Input`] naming `⟨seed⟩`/`⟨episodes⟩`.
pub fn check_set_range(seed: u64, episodes: u64) -> Result<(), JobError> {
    check_seed_range(seed, episodes, "⟨seed⟩/⟨episodes⟩")?;
    if episodes > MAX_SET_EPISODES as u64 {
        return Err(JobError::Input(format!(
            "⟨episodes⟩: {episodes}: a scenario set holds at most {MAX_SET_EPISODES} episodes"
        )));
    }
    Ok(())
}

/// The file text of `set`, refused when it would be larger than a set file may be
/// ([`MAX_SET_BYTES`]), so that every written set reads back.
///
/// # Errors
/// [`JobError::Input`] naming `⟨episodes⟩`.
pub fn set_file_text(set: &ScenarioSet) -> Result<String, JobError> {
    let text = set.to_toml_string();
    if text.len() as u64 > MAX_SET_BYTES {
        return Err(JobError::Input(format!(
            "⟨episodes⟩: the set would take {} bytes, more than a scenario set file may hold ({MAX_SET_BYTES}); draw fewer episodes",
            text.len()
        )));
    }
    Ok(text)
}

/// The feasibility loop's accepted scenario of every seed of `seeds`, in that order.
/// `on_seed` is called after each (progress bars).
///
/// # Errors
/// The first environment error in seed order (e.g. a seed without a feasible scenario).
pub fn draw_scenario_set(
    env: &EnvConfig,
    scenario: &Scenario,
    layer: Arc<StaticLayer>,
    map: MapRef,
    seeds: &[u64],
    pool: &rayon::ThreadPool,
    on_seed: &(dyn Fn() + Sync),
) -> Result<ScenarioSet, EnvError> {
    let make_env = || ReplanEnv::new(env.clone(), scenario, layer.clone());
    drop(make_env()?);
    let episodes: Vec<Result<SetEpisode, EnvError>> = pool.install(|| {
        seeds
            .par_iter()
            .map_init(
                || make_env().map_err(|e| e.to_string()),
                |e, &seed| {
                    let e = e.as_mut().map_err(|m| EnvError::Build(m.clone()))?;
                    let found = e.find_scenario(seed)?;
                    on_seed();
                    let mut entry = SetEpisode::from_draw(seed, &found.draw);
                    entry.rejected = Some(found.rejected);
                    entry.legacy_words_before = found.legacy_words_before;
                    entry.ol_m = Some(found.length);
                    Ok(entry)
                },
            )
            .collect()
    });
    Ok(ScenarioSet {
        map,
        rng: env.rng.name().to_owned(),
        // The layer's grid is the loaded map's: evaluation checks the set against it.
        map_fingerprint: Some(map_fingerprint(&layer.grid)),
        episodes: episodes.into_iter().collect::<Result<_, _>>()?,
    })
}
