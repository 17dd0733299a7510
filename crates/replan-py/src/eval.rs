//! `replan.evaluate`: the evaluation of `replan eval` (the same runner, records, summaries and
//! intervals) over any list of seeds, with rule strategies, a DQN model file, or policies the
//! caller supplies (the Python module wraps a callable as one).

use std::path::Path;
use std::sync::{Arc, Mutex};

use replan_dqn::DqnPolicy;
use replan_eval::{
    Cell, EpisodeRecord, PolicyFactory, Summary, SummaryConfig, Table, TableFormat,
    records_as_written, run_cell, summarise_with,
};
use replan_pomdp::ReplanPolicy;
use replan_strategies::{OracleSpec, StrategySpec, parse_strategy_list, spec_setting_error};

use crate::error::{ArgError, Result};
use crate::progress::EpisodeCounter;
use crate::spec::ResolvedEnv;
use crate::vector::check_threads;

/// Most seeds one evaluation takes: `replan eval`'s cap on episodes per cell
/// (`replan_run::MAX_EPISODES`), which the bindings do not depend on. docs/limits.md.
pub const MAX_SEEDS: usize = 1_000_000;

/// Most maps one evaluation takes (a sanity bound: each map loads its own static layer).
pub const MAX_MAPS: usize = 64;

/// Checks the `map` list as `replan eval --map` does: each map once (`16` and `" 16"` are
/// one map), at most [`MAX_MAPS`].
///
/// # Errors
/// [`ArgError`] on `map`, with the CLI's wording (`16 listed twice`).
pub fn check_maps(maps: &[String]) -> Result<(), ArgError> {
    if maps.len() > MAX_MAPS {
        return Err(ArgError::new(
            "map",
            format!("{} maps: expected at most {MAX_MAPS}", maps.len()),
        ));
    }
    let keys: Vec<_> = maps
        .iter()
        .map(|m| replan_pomdp::map_ref_from_arg(m.trim()))
        .collect();
    for (i, k) in keys.iter().enumerate() {
        if keys[..i].contains(k) {
            return Err(ArgError::new(
                "map",
                format!("{} listed twice", maps[i].trim()),
            ));
        }
    }
    Ok(())
}

/// Checks `seeds` as an experiment file's `seeds` are checked: each seed once, at least one,
/// at most [`MAX_SEEDS`].
///
/// # Errors
/// [`ArgError`] on `seeds`, with the experiment file's wording (`seed 3 listed twice`).
pub fn check_seeds(seeds: &[u64]) -> Result<(), ArgError> {
    if seeds.is_empty() {
        return Err(ArgError::new("seeds", "expected at least one seed"));
    }
    if seeds.len() > MAX_SEEDS {
        return Err(ArgError::new(
            "seeds",
            format!("{} seeds: expected at most {MAX_SEEDS}", seeds.len()),
        ));
    }
    let mut seen = std::collections::HashSet::with_capacity(seeds.len());
    if let Some(dup) = seeds.iter().find(|s| !seen.insert(**s)) {
        return Err(ArgError::new("seeds", format!("seed {dup} listed twice")));
    }
    Ok(())
}

/// One evaluated strategy: its label in the tables and a factory of one policy per worker.
pub struct Candidate<'a> {
    pub label: String,
    pub factory: Box<PolicyFactory<'a>>,
}

/// The result of an evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalOutput {
    /// One per (map, planners, strategy), in the order of `replan eval`.
    pub summaries: Vec<Summary>,
    /// One per episode (floats as `episodes.csv` stores them), map by map, strategy by
    /// strategy, in seed order.
    pub records: Vec<EpisodeRecord>,
    /// The paper-layout table in Markdown.
    pub table_markdown: String,
}

/// Strategies by name as `replan eval --strategy` takes them: `all` (Table I's five rows), rule
/// names, Nav2 triggers with parameters (`nav2-rate:hz=2`), behaviour trees (`bt:FILE.xml`),
/// each item possibly a comma list; parsed by [`StrategySpec`], labelled with its canonical
/// form, in order, without repeats.
///
/// # Errors
/// [`ArgError`] on `strategy` for a name that does not parse or a tree that does not import.
pub fn rule_candidates(names: &[String]) -> Result<Vec<Candidate<'static>>, ArgError> {
    // No names: only the caller's policies or model run.
    if names.iter().all(|n| n.trim().is_empty()) {
        return Ok(Vec::new());
    }
    let labels = parse_strategy_list(&names.join(","), false).map_err(|e| {
        if e.value.as_deref() == Some("dqn") {
            ArgError::new(
                "strategy",
                "dqn: evaluated by passing model=PATH (a model.safetensors or an SB3 zip)",
            )
        } else {
            ArgError::from(e)
        }
    })?;
    labels
        .into_iter()
        .map(|label| {
            if OracleSpec::parse(&label).is_some() {
                return Err(ArgError::new(
                    "strategy",
                    format!("{label}: the oracle forks episodes; evaluate it with `replan eval`"),
                ));
            }
            let spec: StrategySpec = label
                .parse()
                .map_err(|e| ArgError::from(spec_setting_error(&label, e)))?;
            let prepared = spec
                .prepare()
                .map_err(|e| ArgError::from(spec_setting_error(&label, e)))?;
            // A prepared tree holds built nodes (Send, not Sync): workers clone it under a lock.
            let prepared = Mutex::new(prepared);
            Ok(Candidate {
                label,
                factory: Box::new(move || {
                    prepared
                        .lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner)
                        .build()
                }),
            })
        })
        .collect()
}

/// The greedy DQN of a model file (ours or an SB3 zip), labelled `dqn`.
///
/// # Errors
/// [`ArgError`] on `model` when the file does not load, or when its `checkpoint.json` says the
/// training did not finish (a killed or stopped run) and `allow_unfinished` is false, as
/// `replan eval` refuses it without `--allow-unfinished`.
pub fn model_candidate(
    path: &Path,
    allow_unfinished: bool,
) -> Result<Candidate<'static>, ArgError> {
    let policy = Arc::new(DqnPolicy::load(path).map_err(|e| ArgError::new("model", e))?);
    if let Some(meta) = policy.meta()
        && !meta.finished
        && !allow_unfinished
    {
        let dir = path.parent().filter(|_| path.is_file()).unwrap_or(path);
        return Err(ArgError::new(
            "model",
            format!(
                "{}: its training did not finish ({} of {} transitions; {} says \"finished\": \
                 false): resume it with `replan train --resume {}`, or pass \
                 allow_unfinished=True to evaluate it anyway",
                path.display(),
                meta.counters.num_timesteps,
                meta.config.total_timesteps,
                dir.join(replan_dqn::META_FILE).display(),
                dir.display()
            ),
        ));
    }
    Ok(Candidate {
        label: "dqn".into(),
        factory: Box::new(move || Box::new((*policy).clone()) as Box<dyn ReplanPolicy>),
    })
}

/// Runs every candidate on every map over `seeds` (on `threads` workers, default all cores)
/// and summarises like `replan eval`; `progress` draws an episode counter on stderr.
///
/// # Errors
/// [`ArgError`] for no seeds, a seed given twice or more than [`MAX_SEEDS`], no candidates,
/// `threads` of 0 or above [`crate::vector::MAX_THREADS`]; the first environment error.
pub fn evaluate(
    envs: &[ResolvedEnv],
    candidates: &[Candidate<'_>],
    seeds: &[u64],
    threads: Option<usize>,
    progress: bool,
) -> Result<EvalOutput> {
    check_seeds(seeds)?;
    check_threads(threads)?;
    for env in envs {
        for &s in seeds {
            env.check_seed("seeds", s)?;
        }
    }
    if candidates.is_empty() {
        return Err(ArgError::new(
            "strategy",
            "nothing to evaluate: give strategy names, a policy or a model",
        )
        .into());
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(cores))
        .thread_name(|k| format!("replan-eval-{k}"))
        .build()
        .map_err(|e| ArgError::new("threads", e))?;
    let mut records = Vec::with_capacity(envs.len() * candidates.len() * seeds.len());
    let total = (envs.len() * candidates.len() * seeds.len()) as u64;
    let counter = EpisodeCounter::new(total, progress);
    for env in envs {
        for c in candidates {
            let cell = Cell {
                map_label: env.map_label.clone(),
                scenario: &env.scenario,
                layer: env.layer.clone(),
                env: env.config.clone(),
                strategy: c.label.clone(),
            };
            let runs = run_cell(&cell, c.factory.as_ref(), seeds, &pool, &|| counter.tick());
            let runs = runs.inspect_err(|_| counter.finish())?;
            records.extend(runs.into_iter().map(|r| r.record));
        }
    }
    counter.finish();
    let records = records_as_written(&records)?;
    let order = SummaryConfig {
        strategy_order: candidates.iter().map(|c| c.label.clone()).collect(),
        ..SummaryConfig::default()
    };
    let summaries = summarise_with(&records, &order);
    let table_markdown = Table::new(&summaries).to_string_in(TableFormat::Markdown);
    Ok(EvalOutput {
        summaries,
        records,
        table_markdown,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::EnvArgs;

    #[test]
    fn strategy_names_expand_like_the_cli() {
        let names = |v: &[&str]| -> Vec<String> {
            rule_candidates(&v.iter().map(|s| s.to_string()).collect::<Vec<_>>())
                .unwrap()
                .into_iter()
                .map(|c| c.label)
                .collect()
        };
        assert_eq!(names(&["all"]), replan_strategies::RULE_STRATEGIES.to_vec());
        assert!(names(&[]).is_empty());
        assert_eq!(names(&["random", "all", "random"]).len(), 6);
        assert_eq!(
            names(&["nav2-rate:hz=2.0,time-based", "nav2-speed"]),
            ["nav2-rate:hz=2", "time-based", "nav2-speed"]
        );
        for bad in [
            "dqn",
            "sometimes",
            "nav2-rate:hz=0",
            "bt:no/such/tree.xml",
            "oracle",
        ] {
            let e = rule_candidates(&[bad.to_string()]).err().unwrap();
            assert_eq!(e.arg, "strategy");
        }
        let e = model_candidate(Path::new("no/such/model.safetensors"), false)
            .err()
            .unwrap();
        assert_eq!(e.arg, "model");
    }

    #[test]
    fn results_do_not_depend_on_threads() {
        let env = EnvArgs::default().resolve().unwrap();
        let c = rule_candidates(&["time-based".to_string()]).unwrap();
        let seeds = [0, 1, 2, 3];
        let a = evaluate(std::slice::from_ref(&env), &c, &seeds, Some(1), false).unwrap();
        let b = evaluate(std::slice::from_ref(&env), &c, &seeds, Some(2), true).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.records.len(), 4);
        assert_eq!(a.summaries.len(), 1);
        assert!(a.table_markdown.contains("time-based"));
        assert!(
            matches!(evaluate(std::slice::from_ref(&env), &c, &[], None, false), Err(crate::Error::Arg(e)) if e.arg == "seeds")
        );
        let e = evaluate(std::slice::from_ref(&env), &c, &[3, 1, 3], None, false).unwrap_err();
        assert_eq!(e.to_string(), "seeds: seed 3 listed twice");
        let e = evaluate(&[env], &c, &[0], Some(100_000), false).unwrap_err();
        assert_eq!(e.to_string(), "threads: 100000: expected at most 1024");
    }

    #[test]
    fn maps_and_seeds_follow_the_clis_rules() {
        let m = |v: &[&str]| check_maps(&v.iter().map(|s| s.to_string()).collect::<Vec<_>>());
        assert!(m(&["16", "9", "maps/a.yaml"]).is_ok());
        assert_eq!(
            m(&["16", "9", "16"]).unwrap_err().to_string(),
            "map: 16 listed twice"
        );
        assert_eq!(
            m(&["16", " 16"]).unwrap_err().to_string(),
            "map: 16 listed twice"
        );
        assert_eq!(
            m(&["a.yaml", "a.yaml"]).unwrap_err().to_string(),
            "map: a.yaml listed twice"
        );
        let many: Vec<String> = (0..=MAX_MAPS).map(|k| format!("m{k}.yaml")).collect();
        assert!(
            check_maps(&many)
                .unwrap_err()
                .to_string()
                .contains("at most 64")
        );
        assert!(check_seeds(&[0, 1, 2]).is_ok());
        assert!(check_seeds(&[]).is_err());
        let big: Vec<u64> = (0..=MAX_SEEDS as u64).collect();
        assert!(
            check_seeds(&big)
                .unwrap_err()
                .to_string()
                .contains("at most 1000000"),
        );
    }
}
