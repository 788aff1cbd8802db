//! The committed splits' generated runways are what their recorded
//! generator version builds from their seed, byte for byte: raising
//! `GENERATOR_VERSION` moved no frozen runway, and `sttw suite build
//! --generator-version 1` rebuilds them.

use std::path::Path;
use sttw_core::eval::{parse_index, RunwaySource};
use sttw_core::terrain::generator::generate_version;

#[test]
fn every_generated_runway_of_the_frozen_splits_rebuilds_byte_for_byte_from_its_version_and_seed() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../suites");
    let mut checked = 0;
    for split in ["validation", "test"] {
        let dir = root.join(split);
        let index = parse_index(&std::fs::read_to_string(dir.join("suite.json")).unwrap(), split).unwrap();
        for r in &index.runways {
            let RunwaySource::Generator { version, seed, difficulty } = r.source else {
                panic!("{split}/{}: not generated", r.file);
            };
            let built = generate_version(version, seed, difficulty).expect("a version this build has");
            let file = std::fs::read_to_string(dir.join(&r.file)).unwrap();
            assert!(
                built.to_json() + "\n" == file,
                "{split}/{}: version {version} seed {seed} builds another runway",
                r.file
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 450, "the 150 validation and 300 test runways");
}
