//! Drawing the accepted scenarios of a range of episode seeds into a [`ScenarioSet`]
//! (`replan scenarios`), in parallel and in seed order.

use std::sync::Arc;

use nav_agents::{MapRef, Scenario, ScenarioSet, SetEpisode};
use nav_world::StaticLayer;
use rayon::prelude::*;
use replan_pomdp::{EnvConfig, EnvError, ReplanEnv};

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
        episodes: episodes.into_iter().collect::<Result<_, _>>()?,
    })
}
