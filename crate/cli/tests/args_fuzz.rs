//! Property test of the command line's argument parsing: any argument
//! vector gets a parse or clap's error, never a panic. Words come from the
//! real flags and values, mixed with junk (NaN, huge numbers, empty, NUL).
//! `STTW_FUZZ_CASES=N` sets the number of cases (docs/limits.md).

use clap::{CommandFactory, Parser};
use proptest::prelude::*;
use sttw_cli::app::Cli;

const WORDS: &[&str] = &[
    "run",
    "eval",
    "eigen",
    "bike",
    "bench",
    "validate",
    "table2",
    "terrain",
    "list",
    "show",
    "gen",
    "plot-training",
    "plot-series",
    "study",
    "train",
    "export",
    "--terrain",
    "--controller",
    "--scenario",
    "--seed",
    "--runs",
    "--k-rid",
    "--json",
    "--speed",
    "--sweep",
    "--policy",
    "--plot",
    "--trace",
    "--name",
    "--episodes",
    "--config",
    "--set",
    "--out",
    "--resume",
    "--batches",
    "--difficulty",
    "--help",
    "-h",
    "--version",
    "training",
    "test1",
    "pid",
    "td3",
    "ryou",
    "none",
    "force",
    "r0",
    "algorithms",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1",
    "0",
    "18446744073709551616",
    "0:10:0.1",
    "1e300:1e300:1",
    "",
    "\u{0}",
    "=",
    "--",
    "tuning.tau=0.5",
    "x=y=z",
];

fn cases() -> ProptestConfig {
    ProptestConfig {
        cases: std::env::var("STTW_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256),
        ..ProptestConfig::default()
    }
}

#[test]
fn the_command_definition_is_consistent() {
    Cli::command().debug_assert();
}

proptest! {
    #![proptest_config(cases())]

    #[test]
    fn any_argument_vector_parses_or_is_refused(words in prop::collection::vec(prop_oneof![4 => prop::sample::select(WORDS).prop_map(String::from), 1 => ".{0,12}"], 0..8)) {
        let argv = std::iter::once("sttw".to_string()).chain(words);
        let _ = Cli::try_parse_from(argv);
    }
}
