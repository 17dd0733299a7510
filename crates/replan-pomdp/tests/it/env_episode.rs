use replan_pomdp::{build_rule, EnvConfig};

use crate::common::{env, run};

#[test]
fn probe_episodes() {
    let mut e = env(16, EnvConfig::default());
    for name in ["no-replan", "time-based", "stuck-based"] {
        let mut p = build_rule(name).unwrap();
        for seed in 0..3 {
            let t = std::time::Instant::now();
            run(&mut e, p.as_mut(), seed);
            eprintln!("{name} seed {seed}: {:?} in {:?}", e.info(), t.elapsed());
        }
    }
}
