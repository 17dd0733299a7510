//! `replan`: reproduce and extend "When to Replan?" (ICRA 2024) from one command line.

use std::process::ExitCode;

mod cli;
mod cmd;
mod failure;
mod output;
mod signals;

fn main() -> ExitCode {
    failure::exit_code(cli::run())
}
