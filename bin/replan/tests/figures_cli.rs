//! `replan render` and `replan plot` end to end: exit codes, the files they write, and the
//! SVG's reference paths and replan markers against the episode's NR.

use std::path::Path;
use std::process::{Command, Output};

fn replan(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_replan"))
        .env("REPLAN_CACHE", "off")
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs the binary")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The integer after `"key":` in a one-line JSON object.
fn json_u64(json: &str, key: &str) -> u64 {
    let pat = format!("\"{key}\":");
    let rest = &json[json
        .find(&pat)
        .unwrap_or_else(|| panic!("no {key} in {json}"))
        + pat.len()..];
    rest.chars()
        .take_while(char::is_ascii_digit)
        .collect::<String>()
        .parse()
        .expect("an integer")
}

#[test]
fn render_svg_and_gif_match_the_episode() {
    let dir = tempfile::tempdir().expect("tempdir");
    let args = [
        "render",
        "--map",
        "16",
        "--seed",
        "8",
        "--strategy",
        "time-based",
        "--out",
        "fig.svg",
        "--gif",
        "anim.gif",
        "--json",
    ];
    let o = replan(&args, dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let json = String::from_utf8(o.stdout).expect("utf8");
    let nr = json_u64(&json, "nr") as usize;
    let steps = json_u64(&json, "control_steps");
    assert!(nr > 0, "{json}");
    let svg = std::fs::read_to_string(dir.path().join("fig.svg")).expect("svg written");
    assert_eq!(svg.matches("class=\"reference-path\"").count(), nr + 1);
    assert_eq!(svg.matches("class=\"replan-marker\"").count(), nr);
    assert!(
        svg.contains("seed 8, time-based"),
        "caption names the episode"
    );
    assert_eq!(json_u64(&json, "gif_frames"), steps + 1);
    let gif = std::fs::read(dir.path().join("anim.gif")).expect("gif written");
    assert!(gif.starts_with(b"GIF89a"));

    // PNG by extension, and the same episode again gives the same SVG bytes.
    let args = [
        "render",
        "--map",
        "16",
        "--seed",
        "8",
        "--strategy",
        "time-based",
        "--out",
        "again.svg",
    ];
    assert!(replan(&args, dir.path()).status.success());
    assert_eq!(
        std::fs::read_to_string(dir.path().join("again.svg")).expect("svg"),
        svg
    );
    let args = [
        "render",
        "--map",
        "16",
        "--seed",
        "8",
        "--strategy",
        "time-based",
        "--out",
        "fig.png",
    ];
    assert!(replan(&args, dir.path()).status.success());
    assert!(
        std::fs::read(dir.path().join("fig.png"))
            .expect("png")
            .starts_with(b"\x89PNG")
    );
}

#[test]
fn render_rejects_bad_input_with_exit_2() {
    let dir = tempfile::tempdir().expect("tempdir");
    let cases: [(&[&str], &str); 5] = [
        (&["render", "--seed", "8", "--out", "fig.jpg"], "fig.jpg"),
        (
            &[
                "render", "--seed", "8", "--out", "fig.svg", "--gif", "anim.mp4",
            ],
            "anim.mp4",
        ),
        (
            &["render", "--strategy", "all", "--out", "fig.svg"],
            "exactly one strategy",
        ),
        (
            &["render", "--strategy", "dqn", "--out", "fig.svg"],
            "--model",
        ),
        (&["render", "--map", "7", "--out", "fig.svg"], "--map 7"),
    ];
    for (args, needle) in cases {
        let o = replan(args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
        assert_eq!(stderr(&o).lines().count(), 1, "one error line");
    }
    assert!(
        !dir.path().join("fig.svg").exists(),
        "nothing written on bad input"
    );
}

#[test]
fn plot_writes_png_and_svg_and_names_a_bad_progress_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = dir.path().join("runs/toy");
    std::fs::create_dir_all(&run).expect("mkdir");
    std::fs::write(
        run.join("progress.csv"),
        "rollout/ep_len_mean,rollout/ep_rew_mean,rollout/exploration_rate,rollout/success_rate,time/episodes,time/fps,time/total_timesteps,train/loss,train/n_updates\n\
         ,,1,,0,500,1000,,0\n40,0.7,0.5,0.8,12,580,2000,0.03,250\n50,0.6,0.05,0.85,27,600,3000,0.01,500\n",
    )
    .expect("fixture");
    let o = replan(&["plot", "runs/toy", "--out", "plots"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["training_curves.png", "training_curves.svg"] {
        let len = std::fs::metadata(dir.path().join("plots").join(f))
            .expect(f)
            .len();
        assert!(len > 1000, "{f}: {len} bytes");
    }

    let o = replan(&["plot", "runs/missing", "--out", "plots"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("runs/missing/progress.csv"),
        "{}",
        stderr(&o)
    );

    std::fs::write(
        run.join("progress.csv"),
        "time/total_timesteps,train/loss\n1000,oops\n",
    )
    .expect("fixture");
    let o = replan(&["plot", "runs/toy"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("progress.csv") && e.contains("train/loss") && e.contains("line 2"),
        "{e}"
    );
}
