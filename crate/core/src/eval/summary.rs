//! A suite's runs summed up by difficulty (and all together): pass rates,
//! the rate where some planner passes, wins where none does, the recorded
//! baselines' rates and failed runs by the feature at their end.

use super::runs::Run;
use super::suite_index::{SuiteIndex, SuiteRunway, BASELINES};
use super::wilson::Rate;
use crate::terrain::FeatureKind;
use serde::Serialize;
use std::collections::BTreeMap;

/// Pass rates on one group of runways.
#[derive(Debug, Clone, Serialize)]
pub struct GroupReport {
    /// `all`, a difficulty (`difficulty 0.25`), `paper` or `handmade`.
    pub group: String,
    /// Every run.
    pub all: Rate,
    /// Runs on runways some planner passes (the bar's denominator).
    pub planner_passable: Rate,
    /// Runways no planner passes that this controller passed in every run.
    pub passed_where_planners_fail: u64,
    pub planners_fail: u64,
    /// Each recorded baseline's own no-noise pass rate on the group, and
    /// `any_planner`.
    pub baselines: BTreeMap<String, Rate>,
    /// Failed runs by the feature at their end.
    pub failures_by_feature: BTreeMap<&'static str, u64>,
}

/// Groups `runs` (of [`super::evaluate`] on `index`'s runways, in its
/// order) by difficulty (or `paper`, `handmade`): `all` first, then the groups in name order.
pub fn summarise(index: &SuiteIndex, runs: &[Run]) -> Vec<GroupReport> {
    let group_of = |r: &Run| index.runways.get(r.runway).map(SuiteRunway::group);
    let mut keys: Vec<String> = vec!["all".into()];
    for r in &index.runways {
        let k = r.group();
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys[1..].sort();
    keys.into_iter()
        .map(|key| {
            let in_group = |g: Option<String>| key == "all" || g.as_deref() == Some(key.as_str());
            let runways: Vec<(usize, &SuiteRunway)> =
                index.runways.iter().enumerate().filter(|(_, r)| in_group(Some(r.group()))).collect();
            let mine: Vec<&Run> = runs.iter().filter(|r| in_group(group_of(r))).collect();
            let passable = |i: usize| index.runways.get(i).is_some_and(SuiteRunway::planner_passes);
            let all = Rate::of(mine.iter().filter(|r| r.completed).count() as u64, mine.len() as u64);
            let pp: Vec<&&Run> = mine.iter().filter(|r| passable(r.runway)).collect();
            let planner_passable = Rate::of(pp.iter().filter(|r| r.completed).count() as u64, pp.len() as u64);
            let fail_runways: Vec<usize> =
                runways.iter().filter(|(_, r)| !r.planner_passes()).map(|(i, _)| *i).collect();
            let passed_where_planners_fail = fail_runways
                .iter()
                .filter(|&&i| {
                    let of_it: Vec<&&Run> = mine.iter().filter(|r| r.runway == i).collect();
                    !of_it.is_empty() && of_it.iter().all(|r| r.completed)
                })
                .count() as u64;
            let mut baselines = BTreeMap::new();
            for b in BASELINES {
                let recorded: Vec<bool> = runways.iter().filter_map(|(_, r)| r.baselines.get(b).copied()).collect();
                if !recorded.is_empty() {
                    baselines.insert(
                        b.to_string(),
                        Rate::of(recorded.iter().filter(|&&p| p).count() as u64, recorded.len() as u64),
                    );
                }
            }
            let any: Vec<bool> = runways.iter().map(|(_, r)| r.planner_passes()).collect();
            baselines
                .insert("any_planner".into(), Rate::of(any.iter().filter(|&&p| p).count() as u64, any.len() as u64));
            let mut failures_by_feature = BTreeMap::new();
            for r in mine.iter().filter(|r| !r.completed) {
                *failures_by_feature.entry(r.feature.map(FeatureKind::as_str).unwrap_or("straight")).or_insert(0) += 1;
            }
            GroupReport {
                group: key,
                all,
                planner_passable,
                passed_where_planners_fail,
                planners_fail: fail_runways.len() as u64,
                baselines,
                failures_by_feature,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::Termination;
    use crate::eval::suite_index::{RunwaySource, SUITE_FORMAT_VERSION};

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
    fn the_summary_counts_planner_passable_runways_and_wins_where_planners_fail() {
        let index = small_index();
        let run = |runway: usize, completed: bool| Run {
            runway,
            seed: 0,
            completed,
            termination: if completed { Termination::Finished } else { Termination::FellOff },
            distance_m: 0.0,
            sim_time_s: 0.0,
            end_x_m: 0.0,
            end_y_m: 0.0,
            feature: (!completed).then_some(FeatureKind::Gate),
        };
        let groups = summarise(&index, &[run(0, false), run(1, true)]);
        let all = &groups[0];
        assert_eq!(all.group, "all");
        assert_eq!((all.all.passed, all.all.total), (1, 2));
        assert_eq!((all.planner_passable.passed, all.planner_passable.total), (0, 1));
        assert_eq!((all.passed_where_planners_fail, all.planners_fail), (1, 1));
        assert_eq!(all.failures_by_feature.get("gate"), Some(&1));
        assert_eq!(
            groups.iter().map(|g| g.group.as_str()).collect::<Vec<_>>(),
            ["all", "difficulty 0.00", "difficulty 1.00"]
        );
    }
}
