//! Episode figures on real short episodes of the 16-pillar map: the SVG has one reference-path
//! polyline per path (NR + 1) and one marker per replan (NR), the same seed gives the same
//! bytes, the PNG and GIF decode to the declared size and frame count, and SVG and PNG carry
//! the same caption, legend and scale bar.

use std::path::Path;
use std::sync::Arc;

use image::AnimationDecoder;
use nav_agents::Scenario;
use nav_world::{StaticLayer, pillar_map};
use replan_eval::EpisodeRun;
use replan_figures::{
    EpisodeFigure, FigureConfig, FigureError, ImageFormat, check_gif_path, episode_gif,
    episode_png, episode_svg, trace_episode,
};
use replan_pomdp::{EnvConfig, EpisodeTrace, ReplanEnv};
use replan_strategies::build_rule;

fn layer() -> Arc<StaticLayer> {
    Arc::new(StaticLayer::new(pillar_map(16).expect("built-in map")))
}

/// One traced episode of `strategy` on the 16-pillar map with the default configuration.
fn episode(layer: &Arc<StaticLayer>, strategy: &str, seed: u64) -> (EpisodeRun, EpisodeTrace) {
    let sc = Scenario::builtin_for_pillars(16).expect("built-in scenario");
    let mut env = ReplanEnv::new(EnvConfig::default(), &sc, layer.clone()).expect("env");
    let mut policy = build_rule(strategy).expect("rule strategy");
    trace_episode(&mut env, policy.as_mut(), seed, "16", strategy).expect("feasible seed")
}

fn count(svg: &str, needle: &str) -> usize {
    svg.matches(needle).count()
}

#[test]
fn svg_has_nr_plus_one_paths_and_nr_markers() {
    let layer = layer();
    // time-based seed 8: a short success; seed 27: one failed replan, then a collision;
    // stuck-based seed 2: no replan at all.
    for (strategy, seed) in [("time-based", 8), ("time-based", 27), ("stuck-based", 2)] {
        let (run, trace) = episode(&layer, strategy, seed);
        let nr = run.record.nr as usize;
        assert_eq!(
            trace.replans.len(),
            nr,
            "{strategy} {seed}: trace and record disagree"
        );
        let fig = EpisodeFigure {
            trace: &trace,
            layer: &layer,
            caption: "test",
        };
        let svg = episode_svg(&fig, &FigureConfig::default());
        assert_eq!(
            count(&svg, "class=\"reference-path\""),
            nr + 1,
            "{strategy} {seed}"
        );
        assert_eq!(
            count(&svg, "class=\"replan-marker\""),
            nr,
            "{strategy} {seed}"
        );
        let failed = trace.replans.iter().filter(|m| !m.success).count();
        assert_eq!(
            count(&svg, "data-success=\"false\""),
            failed,
            "{strategy} {seed}"
        );
        assert_eq!(count(&svg, "class=\"robot-trajectory\""), 1);
        assert_eq!(count(&svg, "class=\"start\""), 1);
        assert_eq!(count(&svg, "class=\"goal\""), 1);
        assert!(count(&svg, "class=\"pillar\"") >= 16);
        assert!(count(&svg, "class=\"inflation-band\"") > 0);
        // Every obstacle is drawn: a disk if static, a track and two disks if it moves.
        let n_obs = trace.obstacles[0].len();
        let tracks = count(&svg, "class=\"obstacle-track\"");
        assert_eq!(count(&svg, "class=\"static-obstacle\"") + tracks, n_obs);
        assert_eq!(count(&svg, "class=\"moving-obstacle\""), 2 * tracks);
        // The trajectory has one point per recorded state.
        let traj = svg
            .split("class=\"robot-trajectory\"")
            .nth(1)
            .expect("trajectory");
        let pts = traj
            .split("points=\"")
            .nth(1)
            .expect("points")
            .split('"')
            .next()
            .expect("attr");
        assert_eq!(pts.split(' ').count(), trace.robot.len());
        assert!(svg.ends_with("</svg>\n"));
    }
}

#[test]
fn failed_replan_episode_really_has_a_failed_replan() {
    // Guards the test above: seed 27 must keep exercising the failed-marker style.
    let layer = layer();
    let (run, trace) = episode(&layer, "time-based", 27);
    assert!(run.record.nr > 0);
    assert!(trace.replans.iter().any(|m| !m.success));
}

#[test]
fn same_seed_same_bytes() {
    let layer = layer();
    let opts = FigureConfig {
        png_size_px: 300,
        ..FigureConfig::default()
    };
    let render = |seed| {
        let (_, trace) = episode(&layer, "time-based", seed);
        let fig = EpisodeFigure {
            trace: &trace,
            layer: &layer,
            caption: "map 16",
        };
        (
            episode_svg(&fig, &opts),
            episode_png(&fig, &opts).expect("png"),
        )
    };
    let (svg_a, png_a) = render(8);
    let (svg_b, png_b) = render(8);
    assert_eq!(svg_a, svg_b);
    assert_eq!(png_a, png_b);
    let (svg_c, _) = render(6);
    assert_ne!(svg_a, svg_c, "another seed draws another episode");
}

#[test]
fn png_has_the_declared_size_and_draws_the_robot() {
    let layer = layer();
    let (_, trace) = episode(&layer, "time-based", 8);
    let fig = EpisodeFigure {
        trace: &trace,
        layer: &layer,
        caption: "",
    };
    let png = episode_png(
        &fig,
        &FigureConfig {
            png_size_px: 400,
            ..FigureConfig::default()
        },
    )
    .expect("png");
    let img = image::load_from_memory_with_format(&png, image::ImageFormat::Png)
        .expect("decodes")
        .to_rgb8();
    // The map part is 400 x 400; the footer (legend and scale bar, no caption) adds rows.
    let (w, h) = img.dimensions();
    assert_eq!(w, 400);
    assert!(h > 400 && h < 520, "height {h}");
    let map = image::imageops::crop_imm(&img, 0, 0, 400, 400).to_image();
    let robot = map.pixels().filter(|p| p.0 == [30, 90, 200]).count();
    let pillar = map.pixels().filter(|p| p.0 == [60, 60, 60]).count();
    assert!(robot > 100, "robot trajectory pixels: {robot}");
    assert!(pillar > 1000, "pillar pixels: {pillar}");
}

/// The longest run of pure black pixels along one row of `img` in rows `y0..`.
fn longest_black_run(img: &image::RgbImage, y0: u32) -> u32 {
    let mut best = 0;
    for y in y0..img.height() {
        let mut run = 0;
        for x in 0..img.width() {
            if img.get_pixel(x, y).0 == [0, 0, 0] {
                run += 1;
                best = best.max(run);
            } else {
                run = 0;
            }
        }
    }
    best
}

#[test]
fn svg_and_png_carry_the_same_caption_legend_and_scale_bar() {
    let layer = layer();
    let (_, trace) = episode(&layer, "time-based", 27);
    let caption = "map 16, seed 27, time-based (dijkstra + dwa): collision";
    let fig = EpisodeFigure {
        trace: &trace,
        layer: &layer,
        caption,
    };
    let opts = FigureConfig {
        png_size_px: 400,
        ..FigureConfig::default()
    };
    let svg = episode_svg(&fig, &opts);
    assert_eq!(count(&svg, "class=\"caption\""), 1);
    assert!(svg.contains(&format!(">{caption}</text>")));
    assert_eq!(count(&svg, "class=\"legend-entry\""), 11);
    for kind in [
        "pillar",
        "inflation-band",
        "static-obstacle",
        "moving-obstacle",
        "reference-path",
        "final-path",
        "robot-trajectory",
        "replan",
        "failed-replan",
        "start",
        "goal",
    ] {
        assert_eq!(count(&svg, &format!("data-kind=\"{kind}\"")), 1, "{kind}");
    }
    // 25 m floor: a 5 m bar, 100 px at the SVG's 20 px per metre.
    assert_eq!(count(&svg, "class=\"scale-bar\" data-metres=\"5\""), 1);
    let bar = svg.split("class=\"scale-bar\"").nth(1).expect("bar");
    assert!(bar.contains("width=\"100.00\""), "{bar}");
    assert!(bar.contains(">5 m</text>"));
    // The footer does not disturb the counted classes of the map.
    assert_eq!(count(&svg, "class=\"start\""), 1);
    assert_eq!(count(&svg, "class=\"replan-marker\""), trace.replans.len());
    let svg_no_band = episode_svg(
        &fig,
        &FigureConfig {
            show_band: false,
            ..opts.clone()
        },
    );
    assert_eq!(count(&svg_no_band, "class=\"legend-entry\""), 10);

    let decode = |png: Vec<u8>| {
        image::load_from_memory_with_format(&png, image::ImageFormat::Png)
            .expect("decodes")
            .to_rgb8()
    };
    let img = decode(episode_png(&fig, &opts).expect("png"));
    // 400 px for 25 m and a 2 m margin on each side: 400 / 29 px per metre, so the 5 m bar is
    // the longest black run, 69 px.
    assert_eq!(longest_black_run(&img, 400), 69);
    // Text: black pixels in the caption line right under the map, none above it.
    let ink = |y0: u32, y1: u32| {
        (y0..y1)
            .flat_map(|y| (0..img.width()).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0 == [0, 0, 0])
            .count()
    };
    assert!(ink(406, 413) > 100, "caption pixels: {}", ink(406, 413));
    // Every legend swatch colour appears in the footer.
    let footer = image::imageops::crop_imm(&img, 0, 400, 400, img.height() - 400).to_image();
    for colour in [
        [60, 60, 60],
        [222, 222, 222],
        [150, 110, 80],
        [230, 140, 30],
        [150, 205, 160],
        [0, 110, 30],
        [30, 90, 200],
        [210, 30, 40],
        [200, 0, 160],
    ] {
        assert!(
            footer.pixels().any(|p| p.0 == colour),
            "legend colour {colour:?} missing"
        );
    }
    // Without a caption the footer is one text line (12 px at this size) shorter, and
    // another caption gives other pixels.
    let bare = decode(episode_png(&EpisodeFigure { caption: "", ..fig }, &opts).expect("png"));
    assert_eq!(img.height() - bare.height(), 12);
    let other = decode(
        episode_png(
            &EpisodeFigure {
                caption: "map 16, seed 27, time-based (dijkstra + dwa): success",
                ..fig
            },
            &opts,
        )
        .expect("png"),
    );
    assert_eq!(other.dimensions(), img.dimensions());
    assert_ne!(other, img);
}

#[test]
fn gif_has_one_frame_per_state_at_100_ms() {
    let layer = layer();
    let (run, trace) = episode(&layer, "time-based", 8);
    let fig = EpisodeFigure {
        trace: &trace,
        layer: &layer,
        caption: "",
    };
    let opts = FigureConfig {
        gif_size_px: 120,
        ..FigureConfig::default()
    };
    let gif = episode_gif(&fig, &opts).expect("gif");
    let dec = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(&gif)).expect("gif header");
    let frames = dec.into_frames().collect_frames().expect("frames");
    assert_eq!(frames.len() as u64, run.record.control_steps + 1);
    assert_eq!(frames[0].buffer().dimensions(), (120, 120));
    assert_eq!(frames[0].delay().numer_denom_ms(), (100, 1));
    // The trajectory grows: more robot-coloured pixels at the end than at reset.
    let robot_px = |f: &image::Frame| {
        f.buffer()
            .pixels()
            .filter(|p| p.0 == [30, 90, 200, 255])
            .count()
    };
    let (first, last) = (robot_px(&frames[0]), robot_px(&frames[frames.len() - 1]));
    assert!(
        last > first + 50,
        "robot pixels: {first} at reset, {last} at the end"
    );
}

#[test]
fn formats_come_from_the_extension() {
    assert_eq!(
        ImageFormat::from_path(Path::new("a/fig.svg")).expect("svg"),
        ImageFormat::Svg
    );
    assert_eq!(
        ImageFormat::from_path(Path::new("fig.PNG")).expect("png"),
        ImageFormat::Png
    );
    for bad in ["fig.jpg", "fig", "fig.svg.tmp"] {
        let e = ImageFormat::from_path(Path::new(bad)).expect_err(bad);
        assert!(matches!(e, FigureError::UnknownFormat { .. }));
        assert!(
            e.to_string().contains(bad) && e.to_string().contains(".svg or .png"),
            "{e}"
        );
    }
    assert!(check_gif_path(Path::new("anim.gif")).is_ok());
    assert!(check_gif_path(Path::new("anim.png")).is_err());
}
