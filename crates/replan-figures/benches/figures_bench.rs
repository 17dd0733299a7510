//! Benchmarks of the episode figures on one fixed traced episode (16 pillars, time-based,
//! seed 37: 194 control steps, NR 20). Each bench asserts its output so a broken renderer
//! cannot report a fast time.

use std::sync::Arc;

use nav_agents::Scenario;
use nav_world::{StaticLayer, pillar_map};
use replan_figures::{
    EpisodeFigure, FigureConfig, episode_gif, episode_png, episode_svg, trace_episode,
};
use replan_pomdp::{EnvConfig, EpisodeTrace, ReplanEnv};
use replan_strategies::build_rule;

fn main() {
    divan::main();
}

fn fixture() -> (Arc<StaticLayer>, EpisodeTrace) {
    let layer = Arc::new(StaticLayer::new(pillar_map(16).expect("built-in map")));
    let sc = Scenario::builtin_for_pillars(16).expect("built-in scenario");
    let mut env = ReplanEnv::new(EnvConfig::default(), &sc, layer.clone()).expect("env");
    let mut policy = build_rule("time-based").expect("rule");
    let (_, trace) =
        trace_episode(&mut env, policy.as_mut(), 37, "16", "time-based").expect("feasible");
    (layer, trace)
}

#[divan::bench(sample_count = 20)]
fn svg(bencher: divan::Bencher<'_, '_>) {
    let (layer, trace) = fixture();
    let fig = EpisodeFigure {
        trace: &trace,
        layer: &layer,
        caption: "bench",
    };
    let opts = FigureConfig::default();
    bencher.bench_local(|| {
        let svg = episode_svg(&fig, &opts);
        assert_eq!(
            svg.matches("class=\"reference-path\"").count(),
            trace.replans.len() + 1
        );
        svg
    });
}

#[divan::bench(sample_count = 10)]
fn png_800px(bencher: divan::Bencher<'_, '_>) {
    let (layer, trace) = fixture();
    let fig = EpisodeFigure {
        trace: &trace,
        layer: &layer,
        caption: "",
    };
    let opts = FigureConfig::default();
    bencher.bench_local(|| {
        let png = episode_png(&fig, &opts).expect("png");
        assert!(png.starts_with(b"\x89PNG"));
        png
    });
}

#[divan::bench(sample_count = 3)]
fn gif_250px(bencher: divan::Bencher<'_, '_>) {
    let (layer, trace) = fixture();
    let fig = EpisodeFigure {
        trace: &trace,
        layer: &layer,
        caption: "",
    };
    let opts = FigureConfig::default();
    bencher.bench_local(|| {
        let gif = episode_gif(&fig, &opts).expect("gif");
        assert!(gif.starts_with(b"GIF89a") && gif.len() > 10_000);
        gif
    });
}
