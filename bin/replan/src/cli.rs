//! Argument parsing (clap derive) and dispatch.

use clap::{Parser, Subcommand};

use crate::cmd;

#[derive(Debug, Parser)]
#[command(
    name = "replan",
    version,
    about = "When to replan? Train, evaluate and sweep replanning strategies for hierarchical robot navigation (ICRA 2024 reproduction)."
)]
pub struct Cli {
    /// Hide progress bars.
    #[arg(long, global = true)]
    pub quiet: bool,
    /// Worker threads for episodes (default: all cores).
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    /// Evaluate DQN models whose training did not finish (`"finished": false` in their
    /// checkpoint.json); without it such a model is refused (exit 2).
    #[arg(long, global = true)]
    pub allow_unfinished: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Map helpers: statistics and export of built-in or ROS maps.
    Map(cmd::map::MapArgs),
    /// Plan one global path and report its length and time.
    Plan(cmd::plan::PlanArgs),
    /// Drive a global + local planner pair on a map without obstacles, never replanning.
    Drive(cmd::drive::DriveArgs),
    /// Evaluate replanning strategies over seeded episodes and print the paper's table.
    Eval(cmd::eval::EvalArgs),
    /// Write the accepted scenarios of a seed range as a scenario set (for eval --scenario-set).
    Scenarios(cmd::scenarios::ScenariosArgs),
    /// Regret of every decision of a strategy: fork the episode, play both actions, compare.
    Counterfactual(cmd::counterfactual::CounterfactualArgs),
    /// A strategy's decisions as a labelled dataset (observation, label; the oracle's with branch values).
    Dataset(cmd::dataset::DatasetArgs),
    /// Our results beside the paper's Table I, II or III.
    Compare(cmd::compare::CompareArgs),
    /// Train the DQN replanner (prioritized replay with the Q-value-difference priority).
    Train(cmd::train::TrainArgs),
    /// Distil a teacher (a lookahead, the oracle) into a DQN-shaped trigger by DAgger.
    Imitate(cmd::imitate::ImitateArgs),
    /// Run an experiment (or one --shard K/N of it), skipping jobs already done.
    Sweep(cmd::sweep::SweepArgs),
    /// Merge a sweep folder's job results and print the paper's table.
    Table(cmd::table::TableArgs),
    /// Draw one episode like the paper's Fig. 3 (SVG or PNG), optionally as an animated GIF.
    Render(cmd::render::RenderArgs),
    /// Draw the training curves of a DQN run (success rate, SGT, loss, epsilon) as PNG and SVG.
    Plot(cmd::plot::PlotArgs),
    /// Export a trained policy (--model) as an ONNX file (input obs, output q; docs/onnx.md).
    Export(cmd::export::ExportArgs),
    /// Tune a Nav2 trigger's parameters over maps (a sweep), with the Pareto front and a BT snippet.
    Tune(cmd::tune::TuneArgs),
    /// The episodes of several strategies on one seed as one self-contained HTML page.
    View(cmd::view::ViewArgs),
    /// Results folders as one HTML page: tables, paired differences, Pareto view, worst episodes.
    Report(cmd::report::ReportArgs),
}

pub fn run() -> anyhow::Result<()> {
    // candle reads RAYON_NUM_THREADS for its kernels; environments get their own sized pool.
    cmd::threads::pin_candle_to_one_thread();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // clap prints help/version (exit 0) or a usage error (exit 2) itself.
            e.exit();
        }
    };
    init_tracing(cli.quiet);
    replan_run::dqn::allow_unfinished(cli.allow_unfinished);
    let common = cmd::Common {
        quiet: cli.quiet,
        threads: cli.threads,
    };
    match cli.command {
        Command::Map(a) => cmd::map::run(a, &common),
        Command::Plan(a) => cmd::plan::run(a, &common),
        Command::Drive(a) => cmd::drive::run(a, &common),
        Command::Eval(a) => cmd::eval::run(a, &common),
        Command::Scenarios(a) => cmd::scenarios::run(a, &common),
        Command::Train(a) => cmd::train::run(a, &common),
        Command::Sweep(a) => cmd::sweep::run(a, &common),
        Command::Table(a) => cmd::table::run(a),
        Command::Render(a) => cmd::render::run(a, &common),
        Command::Plot(a) => cmd::plot::run(a, &common),
        Command::Compare(a) => cmd::compare::run(a, &common),
        Command::Tune(a) => cmd::tune::run(a, &common),
        Command::Counterfactual(a) => cmd::counterfactual::run(a, &common),
        Command::Dataset(a) => cmd::dataset::run(a, &common),
        Command::Imitate(a) => cmd::imitate::run(a, &common),
        Command::Export(a) => cmd::export::run(a),
        Command::View(a) => cmd::view::run(a),
        Command::Report(a) => cmd::report::run(a),
    }
}

/// Log lines on stderr: warnings (errors only under `--quiet`) unless `REPLAN_LOG` says
/// otherwise; colour only on a terminal, never in a log file.
fn init_tracing(quiet: bool) {
    use std::io::IsTerminal;
    let level = if quiet { "error" } else { "warn" };
    let filter = tracing_subscriber::EnvFilter::try_from_env("REPLAN_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(level));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .try_init();
}
