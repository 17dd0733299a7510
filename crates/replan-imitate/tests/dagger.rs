//! DAgger on the real POMDP with a teacher whose rule is a known function of the observation:
//! the student reaches it; iteration i's data are the states the mixture of iteration i visits;
//! a stopped and resumed run ends with the same bytes as an uninterrupted one, on any thread
//! count.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use nav_agents::Scenario;
use nav_world::rng::mix;
use nav_world::{StaticLayer, pillar_map};
use replan_dqn::DqnPolicy;
use replan_eval::Cell;
use replan_imitate::{
    DATASET_FILE, Dagger, DaggerProgress, DaggerStatus, ImitateConfig, IterationRow, Loss, Quiet,
    Rows, read_state, streams,
};
use replan_pomdp::{Action, EnvConfig, PolicyContext, ReplanEnv, ReplanPolicy};

/// Replans exactly when the goal lies to the left of the heading.
#[derive(Clone)]
struct GoalLeft;

impl ReplanPolicy for GoalLeft {
    fn name(&self) -> String {
        "goal-left".into()
    }
    fn reset(&mut self, _seed: u64) {}
    fn act(&mut self, ctx: &PolicyContext<'_>) -> Action {
        let (x, y) = (ctx.obs[0], ctx.obs[1]);
        if y > 0.0 && x.is_finite() {
            Action::Replan
        } else {
            Action::Keep
        }
    }
    fn box_clone(&self) -> Option<Box<dyn ReplanPolicy>> {
        Some(Box::new(self.clone()))
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn config() -> ImitateConfig {
    ImitateConfig {
        iterations: 3,
        episodes_per_iteration: 6,
        beta: 0.0,
        history: 1,
        net_arch: vec![32, 32],
        epochs: 12,
        validation: 0.2,
        seed: 5,
        ..ImitateConfig::default()
    }
}

/// The DAgger run of `cfg` on 9 pillars with the goal-left teacher.
fn dagger<'a>(
    sc: &'a Scenario,
    cfg: &ImitateConfig,
    teacher: &'a replan_eval::PolicyFactory<'a>,
) -> Dagger<'a> {
    Dagger {
        cell: Cell {
            map_label: "9".into(),
            scenario: sc,
            layer: Arc::new(StaticLayer::new(pillar_map(9).unwrap())),
            env: EnvConfig::default(),
            strategy: "imitate".into(),
        },
        teacher,
        teacher_name: "goal-left".into(),
        env_name: "map 9, dijkstra + dwa".into(),
        config: cfg.clone(),
    }
}

fn run(
    sc: &Scenario,
    cfg: &ImitateConfig,
    out: &Path,
    resume: bool,
    threads: usize,
    stop: Option<Arc<AtomicBool>>,
    progress: &dyn DaggerProgress,
) -> replan_imitate::DaggerReport {
    let teacher = || Box::new(GoalLeft) as Box<dyn ReplanPolicy>;
    dagger(sc, cfg, &teacher)
        .run(out, resume, &pool(threads), stop, progress)
        .unwrap()
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap()
}

#[test]
fn the_student_reaches_a_rule_of_the_observation_on_its_own_states() {
    let sc = Scenario::builtin_for_pillars(9).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cfg = ImitateConfig {
        iterations: 8,
        episodes_per_iteration: 10,
        ..config()
    };
    let report = run(&sc, &cfg, dir.path(), false, 2, None, &Quiet);
    let agreement: Vec<f64> = report
        .state
        .curve
        .iter()
        .filter_map(|r| r.agreement)
        .collect();
    eprintln!("agreement per iteration: {agreement:?}");
    assert_eq!(report.status, DaggerStatus::Finished);
    let first = &report.state.curve[0];
    assert!(
        (0.1..0.9).contains(&first.teacher_replan_share),
        "the rule must not be one-sided: {first:?}"
    );
    // The goal often lies almost dead ahead, where the rule flips on centimetres: overall 90 %,
    // and 95 % where the goal is more than 10 cm off the heading line (below; measured 95.6 %).
    let last = report.state.curve.last().unwrap();
    assert!(last.val_acc.unwrap() >= 0.9, "held-out accuracy {last:?}");
    assert!(
        last.agreement.unwrap() >= 0.85,
        "agreement on the student's own states {last:?}"
    );
    // The written model decides as the teacher on fresh episodes it drives itself.
    let mut student = DqnPolicy::load(dir.path()).unwrap();
    assert_eq!(student.history(), 1);
    let layer = Arc::new(StaticLayer::new(pillar_map(9).unwrap()));
    let mut env = ReplanEnv::new(EnvConfig::default(), &sc, layer).unwrap();
    let (mut agree, mut n, mut agree_clear, mut clear) = (0, 0, 0, 0);
    for seed in 900..910 {
        student.reset(seed);
        env.try_reset(seed).unwrap();
        while !env.is_done() {
            let ctx = env.policy_context();
            let a = student.act(&ctx);
            let same = usize::from(a == GoalLeft.act(&ctx));
            agree += same;
            n += 1;
            if ctx.obs[1].abs() > 0.1 {
                agree_clear += same;
                clear += 1;
            }
            env.step_action(a);
        }
    }
    assert!(agree as f64 / n as f64 >= 0.9, "{agree} / {n}");
    assert!(
        clear > n / 2,
        "{clear} of {n} decisions clear of the boundary"
    );
    assert!(
        agree_clear as f64 / clear as f64 >= 0.95,
        "{agree_clear} / {clear}"
    );
}

#[test]
fn each_iteration_holds_the_states_its_driver_visits() {
    let sc = Scenario::builtin_for_pillars(9).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cfg = ImitateConfig {
        iterations: 2,
        episodes_per_iteration: 3,
        ..config()
    };
    run(&sc, &cfg, dir.path(), false, 2, None, &Quiet);
    let rows = Rows::read(&dir.path().join(DATASET_FILE)).unwrap();
    // Iteration 1 (beta = 0) is driven by iteration 0's student alone: replaying its model on
    // each episode seed must visit exactly the stored observations and take the stored actions.
    let model = dir.path().join("iterations/00/model.safetensors");
    let layer = Arc::new(StaticLayer::new(pillar_map(9).unwrap()));
    let mut env = ReplanEnv::new(EnvConfig::default(), &sc, layer).unwrap();
    for j in 0..3u32 {
        let ep = cfg.episodes_per_iteration + j;
        let mine: Vec<usize> = (0..rows.len()).filter(|&r| rows.episode[r] == ep).collect();
        assert!(!mine.is_empty());
        let seed = mix(cfg.seed, &[streams::EPISODE_SEED, 1, u64::from(j)]);
        let mut student = DqnPolicy::load(&model).unwrap();
        student.reset(seed);
        env.try_reset(seed).unwrap();
        let mut k = 0;
        while !env.is_done() {
            let r = mine[k];
            assert_eq!(
                &rows.obs[r * 62..(r + 1) * 62],
                env.observation(),
                "episode {ep} step {k}"
            );
            let a = student.act(&env.policy_context());
            assert_eq!(a.index() as u8, rows.taken[r]);
            env.step_action(a);
            k += 1;
        }
        assert_eq!(k, mine.len());
    }
}

/// Sets the flag at the first episode of iteration 1 (a stop in the middle of an iteration).
struct StopInIterationOne(Arc<AtomicBool>, AtomicBool);

impl DaggerProgress for StopInIterationOne {
    fn iteration_started(&self, iteration: u32, _episodes: u32) {
        self.1.store(iteration == 1, Ordering::SeqCst);
    }
    fn episode_done(&self) {
        if self.1.load(Ordering::SeqCst) {
            self.0.store(true, Ordering::SeqCst);
        }
    }
    fn iteration_done(&self, _row: &IterationRow) {}
}

#[test]
fn a_stopped_run_resumes_to_the_same_bytes_on_any_thread_count() {
    let sc = Scenario::builtin_for_pillars(9).unwrap();
    let cfg = ImitateConfig {
        loss: Loss::Ce,
        beta: 0.5,
        ..config()
    };
    let whole = tempfile::tempdir().unwrap();
    run(&sc, &cfg, whole.path(), false, 1, None, &Quiet);
    let parts = tempfile::tempdir().unwrap();
    let flag = Arc::new(AtomicBool::new(false));
    let stopper = StopInIterationOne(flag.clone(), AtomicBool::new(false));
    let first = run(&sc, &cfg, parts.path(), false, 2, Some(flag), &stopper);
    assert_eq!(first.status, DaggerStatus::Stopped);
    assert_eq!(read_state(parts.path()).unwrap().iterations_done, 1);
    let second = run(&sc, &cfg, parts.path(), true, 2, None, &Quiet);
    assert_eq!(second.status, DaggerStatus::Finished);
    for f in [
        "model.safetensors",
        DATASET_FILE,
        "iterations/02/student.safetensors",
    ] {
        assert_eq!(
            bytes(&whole.path().join(f)),
            bytes(&parts.path().join(f)),
            "{f}"
        );
    }
    // A resume with other settings is refused, naming the state file.
    let other = ImitateConfig { epochs: 3, ..cfg };
    let teacher = || Box::new(GoalLeft) as Box<dyn ReplanPolicy>;
    let e = dagger(&sc, &other, &teacher)
        .run(parts.path(), true, &pool(1), None, &Quiet)
        .unwrap_err()
        .to_string();
    assert!(e.contains("imitate.json") && e.contains("config"), "{e}");
}

#[test]
fn selection_returns_the_best_scoring_iteration_and_says_which() {
    let sc = Scenario::builtin_for_pillars(9).unwrap();
    let cfg = ImitateConfig {
        select_episodes: 6,
        ..config()
    };
    let out = tempfile::tempdir().unwrap();
    let r = run(&sc, &cfg, out.path(), false, 2, None, &Quiet);
    assert_eq!(r.status, DaggerStatus::Finished);
    let s = read_state(out.path()).unwrap();
    assert_eq!(s.selection_sr.len(), cfg.iterations as usize);
    let best = s.selected.expect("selected") as usize;
    // The best score, ties to the later iteration.
    let top = s.selection_sr.iter().copied().fold(f64::MIN, f64::max);
    assert_eq!(s.selection_sr[best], top);
    assert!(s.selection_sr[best + 1..].iter().all(|&v| v < top));
    // The returned model is that iteration's student, byte for byte.
    assert_eq!(
        bytes(&out.path().join("model.safetensors")),
        bytes(
            &out.path()
                .join(format!("iterations/{best:02}/model.safetensors"))
        )
    );
    // Each score is that student's SR over seeds SELECTION_SEED.. as `replan eval` plays them.
    let student = DqnPolicy::load(&out.path().join(format!("iterations/{best:02}"))).unwrap();
    let teacher = || Box::new(GoalLeft) as Box<dyn ReplanPolicy>;
    let d = dagger(&sc, &cfg, &teacher);
    let seeds: Vec<u64> = (0..6).map(|k| replan_imitate::SELECTION_SEED + k).collect();
    let f = move || Box::new(student.clone()) as Box<dyn ReplanPolicy>;
    let runs = replan_eval::run_cell(&d.cell, &f, &seeds, &pool(1), &|| {}).unwrap();
    let wins = runs
        .iter()
        .filter(|r| r.record.outcome == replan_eval::Outcome::Success)
        .count();
    assert_eq!(s.selection_sr[best], 100.0 * wins as f64 / 6.0);
    // Without selection the state has no such fields and the model is the last iteration's.
    let plain = tempfile::tempdir().unwrap();
    run(&sc, &config(), plain.path(), false, 1, None, &Quiet);
    let text = std::fs::read_to_string(plain.path().join("imitate.json")).unwrap();
    assert!(!text.contains("select"), "{text}");
    assert_eq!(
        bytes(&plain.path().join("model.safetensors")),
        bytes(&plain.path().join("iterations/02/model.safetensors"))
    );
}
