//! Benchmarks of the evaluation pipeline: summarising (bootstrap-dominated) and table rendering.
//! Each bench asserts its output so a broken build cannot report a fast time.

use replan_eval::{EpisodeRecord, RawEpisode, Table, TableFormat, summarise};

fn main() {
    divan::main();
}

/// Six strategies x 100 episodes on one map, like one Table I block.
fn records() -> Vec<EpisodeRecord> {
    let strategies = [
        "no-replan",
        "distance-based",
        "stuck-based",
        "time-based",
        "time-with-patience",
        "dqn",
    ];
    let mut v = Vec::new();
    for (k, s) in strategies.iter().enumerate() {
        for seed in 0..100u64 {
            let h = nav_world::rng::mix(seed, &[k as u64]);
            v.push(EpisodeRecord::from_outcome(RawEpisode {
                seed,
                map: "16".into(),
                global: "dijkstra".into(),
                local: "dwa".into(),
                strategy: (*s).into(),
                reached_goal: h % 10 < 7,
                collided: h % 10 == 9,
                control_steps: 150 + h % 350,
                ot_s: 14.0,
                ol_m: 28.0,
                al_m: 28.0 + (h % 100) as f64 / 10.0,
                nr: h % 40,
                failed_plans: 0,
            }));
        }
    }
    v
}

#[divan::bench]
fn summarise_600_episodes(bencher: divan::Bencher<'_, '_>) {
    let recs = records();
    bencher.bench(|| {
        let s = summarise(divan::black_box(&recs));
        assert_eq!(s.len(), 6);
        assert!(
            s.iter()
                .all(|s| s.episodes == 100 && s.sgt_lo <= s.sgt && s.sgt <= s.sgt_hi)
        );
        s
    });
}

#[divan::bench]
fn render_markdown_and_latex(bencher: divan::Bencher<'_, '_>) {
    let table = Table::new(&summarise(&records()));
    bencher.bench(|| {
        let md = table.to_string_in(TableFormat::Markdown);
        let tex = table.to_string_in(TableFormat::Latex);
        assert_eq!(md.lines().filter(|l| l.starts_with("| ")).count(), 7);
        assert!(tex.contains("\\bottomrule"));
        (md, tex)
    });
}

#[divan::bench]
fn bootstrap_100_values(bencher: divan::Bencher<'_, '_>) {
    let sample: Vec<f64> = (0..100).map(|i| (i % 7) as f64 / 7.0).collect();
    let cfg = replan_eval::BootstrapConfig::default();
    bencher.bench(|| {
        let ci = replan_eval::bootstrap_mean(divan::black_box(&sample), &cfg).unwrap();
        assert!(ci.lo < ci.hi);
        ci
    });
}
