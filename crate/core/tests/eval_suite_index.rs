//! A suite's index read from text: refused by field, never a panic.

use proptest::prelude::*;
use std::collections::BTreeMap;
use sttw_core::eval::{
    parse_index, parse_runway, RunwaySource, SuiteError, SuiteIndex, SuiteRunway, SUITE_FORMAT_VERSION,
};

fn small_index() -> SuiteIndex {
    SuiteIndex {
        format_version: SUITE_FORMAT_VERSION,
        split: "t".into(),
        purpose: String::new(),
        runways: vec![
            SuiteRunway {
                file: "gen-1.json".into(),
                source: RunwaySource::Generator { version: 1, seed: 1, difficulty: 0.0 },
                baselines: BTreeMap::from([("ryou".into(), true)]),
            },
            SuiteRunway {
                file: "gen-2.json".into(),
                source: RunwaySource::Generator { version: 1, seed: 2, difficulty: 1.0 },
                baselines: BTreeMap::from([("ryou".into(), false)]),
            },
        ],
    }
}

#[test]
fn an_index_that_escapes_its_directory_or_names_an_unknown_baseline_is_refused_by_field() {
    let ok = serde_json::to_string(&small_index()).unwrap();
    assert_eq!(parse_index(&ok, "i").unwrap(), small_index());
    for (from, to, says) in [
        ("gen-1.json", "../x.json", "bare name"),
        ("gen-2.json", "gen-1.json", "listed twice"),
        ("\"ryou\":false", "\"dqn\":false", "baseline `dqn`"),
        ("\"difficulty\":1.0", "\"difficulty\":7.0", "not in [0, 1]"),
        ("\"format_version\":1", "\"format_version\":9", "format_version 9"),
        ("\"split\"", "\"splitt\"", "unknown field `splitt`"),
    ] {
        let e = parse_index(&ok.replace(from, to), "i").unwrap_err().to_string();
        assert!(e.starts_with("i: ") && e.contains(says), "{from} -> {to}: {e}");
    }
}

#[test]
fn the_committed_paper_split_parses_and_a_broken_runway_names_its_file() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../suites/paper");
    let text = std::fs::read_to_string(format!("{dir}/suite.json")).unwrap();
    let index = parse_index(&text, "suite.json").unwrap();
    assert_eq!((index.split.as_str(), index.runways.len()), ("paper", 5));
    for (i, r) in index.runways.iter().enumerate() {
        let t = std::fs::read_to_string(format!("{dir}/{}", r.file)).unwrap();
        parse_runway(&t, i, &r.file).unwrap();
        assert_eq!(r.difficulty(), None);
    }
    let e = parse_runway("{}", 3, "suites/x.json").unwrap_err();
    assert!(matches!(e, SuiteError::Terrain { index: 3, .. }));
    assert!(e.to_string().starts_with("suites/x.json: runway 3: "), "{e}");
}

fn cases(default: u32) -> u32 {
    std::env::var("STTW_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(256), ..ProptestConfig::default() })]
    /// Any text is either an index or an error, never a panic.
    #[test]
    fn any_text_is_an_index_or_a_named_error(text in ".{0,400}") {
        let _ = parse_index(&text, "fuzz");
    }

    /// A valid index with one field mutated to arbitrary JSON still parses
    /// or fails with a message.
    #[test]
    fn a_mutated_index_never_panics(field in 0usize..6, value in prop_oneof![Just("null".to_string()), Just("-1".to_string()), Just("1e400".to_string()), "[a-z./]{0,12}".prop_map(|s| format!("\"{s}\"")), any::<i64>().prop_map(|v| v.to_string())]) {
        let mut v: serde_json::Value = serde_json::to_value(small_index()).unwrap();
        let key = ["format_version", "split", "runways", "purpose", "file", "difficulty"][field];
        match key {
            "file" => v["runways"][0]["file"] = serde_json::from_str(&value).unwrap_or(serde_json::Value::Null),
            "difficulty" => v["runways"][0]["source"]["difficulty"] = serde_json::from_str(&value).unwrap_or(serde_json::Value::Null),
            k => v[k] = serde_json::from_str(&value).unwrap_or(serde_json::Value::Null),
        }
        let _ = parse_index(&v.to_string(), "fuzz");
    }
}
