//! The `sttw` command line: its subcommands (clap) and their dispatch. The
//! binary (`main.rs`) only parses and reports; tests parse too.

use crate as cli;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "sttw",
    version,
    about = "Single-track two-wheeled robot on narrow terrain: simulate, train, evaluate"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// A bike's parameters (benchmark format), checked, with its critical speeds.
    Bike(cli::bike::BikeArgs),
    /// Eigenvalues of the bike linearised about upright straight running.
    Eigen(cli::eigen::EigenArgs),
    /// Run one episode of a controller on a terrain.
    Run(cli::run::RunArgs),
    /// Table 2: the classical planners (APF, Ryou, RRT*) + pure pursuit + lean PID, and TD3.
    Table2(cli::table2::Table2Args),
    /// Terrains: show a map, generate one, list the built-ins.
    #[command(subcommand)]
    Terrain(cli::terrain_cmd::TerrainCommand),
    /// Check the bike model against the published benchmark.
    Validate(cli::validate::ValidateArgs),
    /// Measure the hot paths (dynamics step, ...).
    Bench(cli::bench::BenchArgs),
    /// Train a controller: TD3 (the paper's), DDPG, SAC or DDQN.
    Train(cli::train::TrainArgs),
    /// Export a run's actor as ONNX.
    Export(cli::export::ExportArgs),
    /// Fit TD3's two critics to an exported actor, frozen (what the playground's fine-tuning starts from).
    Critics(cli::critics::CriticsArgs),
    /// Several exported actors as one whose torque is their mean.
    Ensemble(cli::ensemble::EnsembleArgs),
    /// A run's model, chosen by its recipe's [select] rule on a validation split.
    Select(cli::select::SelectArgs),
    /// Evaluate an exported actor (or a baseline) on terrains or a benchmark suite.
    Eval(cli::eval::EvalArgs),
    /// The frozen benchmark suite (suites/): build its splits.
    #[command(subcommand)]
    Suite(cli::suite::SuiteCommand),
    /// Draw a run's learning curves (Fig. 16 style).
    PlotTraining(cli::plot_training::PlotTrainingArgs),
    /// Named (x, y) series from a CSV (series,x,y) as lines on one PNG.
    PlotSeries(cli::plot_series::PlotSeriesArgs),
    /// The paper's comparisons (§5.4–5.6): train a grid of runs, or --report it.
    Study(cli::study::StudyArgs),
}

/// Runs the parsed command.
pub fn run(cli: &Cli) -> anyhow::Result<()> {
    match &cli.command {
        Command::Eigen(a) => cli::eigen::run(a),
        Command::Bike(a) => cli::bike::run(a),
        Command::Bench(a) => cli::bench::run(a),
        Command::Validate(a) => cli::validate::run(a),
        Command::Run(a) => cli::run::run(a),
        Command::Table2(a) => cli::table2::run(a),
        Command::Terrain(c) => cli::terrain_cmd::run(c),
        Command::Train(a) => cli::train::run(a),
        Command::Export(a) => cli::export::run(a),
        Command::Critics(a) => cli::critics::run(a),
        Command::Ensemble(a) => cli::ensemble::run(a),
        Command::Select(a) => cli::select::run(a),
        Command::Eval(a) => cli::eval::run(a),
        Command::Suite(c) => cli::suite::run(c),
        Command::PlotTraining(a) => cli::plot_training::run(a),
        Command::PlotSeries(a) => cli::plot_series::run(a),
        Command::Study(a) => cli::study::run(a),
    }
}
