//! Whole episodes through the public API: the ends work, seeds repeat.

use sttw_core::control::{Controller, LaneKeeper, LeanPid, LeanPidParams};
use sttw_core::env::{
    run_episode, Env, EnvError, EnvParams, EpisodeOutcome, Observation, Scenario, StepInfo, Termination,
};
use sttw_core::terrain::{builtin, Terrain};

fn lane_keeper(env: &Env) -> LaneKeeper {
    LaneKeeper::from_start(env.info(), LeanPid::new(LeanPidParams::default()))
}

fn run(terrain: Terrain, scenario: Scenario, seed: u64) -> (EpisodeOutcome, Env) {
    let mut env = Env::new(terrain, EnvParams::default(), scenario).unwrap();
    let mut c = lane_keeper(&env);
    let out = run_episode(&mut env, &mut c, seed, true).unwrap();
    (out, env)
}

/// A terrain from JSON with one straight 1 m road from x = −3 to 103 m.
fn road_with(obstacles: &str, extra_pieces: &str) -> Terrain {
    let json = format!(
        r#"{{"version": 1, "name": "hand", "pieces": [
            {{"kind": "road", "centerline_m": [[-3, 0, 3], [103, 0, 3]], "width_m": 1.0}} {extra_pieces}],
          "obstacles": [{obstacles}],
          "start": {{"x_m": 0, "y_m": 0}}, "finish_x_m": 100, "time_limit_s": 20}}"#
    );
    Terrain::from_json(&json).unwrap()
}

#[test]
fn pid_finishes_the_straight_terrain() {
    let (out, _) = run(builtin("straight").unwrap(), Scenario::None, 0);
    assert_eq!(out.termination, Termination::Finished, "{out:?}");
    assert!(out.completed);
    assert!(out.distance_m >= 100.0);
    // It drove straight: the rear contact stayed well inside the 1 m road.
    let worst = out.trace.iter().map(|r| r.y_m.abs()).fold(0.0, f64::max);
    assert!(worst < 0.2, "lateral excursion {worst} m");
}

#[test]
fn pid_falls_off_the_training_terrain_at_its_first_lateral_offset() {
    let (out, _) = run(builtin("training").unwrap(), Scenario::None, 0);
    assert_eq!(out.termination, Termination::FellOff, "{out:?}");
    // Platform 1 is 8 m long from x = 15: the road leaving it is offset, so
    // a lane keeper holding y = 0 drops off soon after it.
    assert!(out.distance_m > 15.0 && out.distance_m < 35.0, "fell at {} m", out.distance_m);
}

#[test]
fn identical_seeds_give_bit_identical_episodes() {
    for scenario in [Scenario::Actuator, Scenario::Force, Scenario::Perception] {
        let (a, _) = run(builtin("straight").unwrap(), scenario, 42);
        let (b, _) = run(builtin("straight").unwrap(), scenario, 42);
        assert_eq!(a.trace, b.trace, "{scenario:?}");
        let (c, _) = run(builtin("straight").unwrap(), scenario, 43);
        if scenario != Scenario::Perception {
            // The lane keeper ignores the grid, so only I and II change its path.
            assert_ne!(a.trace, c.trace, "{scenario:?}: a different seed must change the episode");
        }
    }
}

#[test]
fn reset_repeats_the_episode_in_the_same_env() {
    let mut env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::Force).unwrap();
    let mut c = lane_keeper(&env);
    let a = run_episode(&mut env, &mut c, 5, true).unwrap();
    let b = run_episode(&mut env, &mut c, 5, true).unwrap();
    assert_eq!(a.trace, b.trace);
}

#[test]
fn hitting_an_obstacle_is_a_collision() {
    // A wall over the left 0.7 m of the road at x = 30, leaving 0.3 m on the right.
    let (out, _) = run(
        road_with(r#"{"polygon_m": [[30, -0.2], [30.5, -0.2], [30.5, 0.6], [30, 0.6]], "height_m": 1.5}"#, ""),
        Scenario::None,
        0,
    );
    assert_eq!(out.termination, Termination::Collided, "{out:?}");
    assert!((out.distance_m - 28.2).abs() < 1.5, "collided at {} m", out.distance_m);
}

#[test]
fn steering_hard_one_way_capsizes_on_a_wide_platform() {
    struct Hard;
    impl Controller for Hard {
        fn name(&self) -> &str {
            "hard"
        }
        fn reset(&mut self) {}
        fn act(&mut self, _: &Observation, _: &StepInfo) -> f64 {
            10.0
        }
    }
    let platform = r#", {"kind": "platform", "polygon_m": [[-3, -40], [103, -40], [103, 40], [-3, 40]], "z_m": 3.0}"#;
    let mut env = Env::new(road_with("", platform), EnvParams::default(), Scenario::None).unwrap();
    let out = run_episode(&mut env, &mut Hard, 0, false).unwrap();
    assert_eq!(out.termination, Termination::Capsized, "{out:?}");
    assert!(out.sim_time_s < 3.0);
}

#[test]
fn time_limit_truncates_rather_than_terminates() {
    let params = EnvParams { time_limit_s: Some(2.0), ..Default::default() };
    let mut env = Env::new(builtin("straight").unwrap(), params, Scenario::None).unwrap();
    let mut c = lane_keeper(&env);
    let (mut obs, mut info) = env.reset(0);
    loop {
        let a = c.act(&obs, &info);
        let s = env.step(a).unwrap();
        if s.terminated || s.truncated {
            assert!(s.truncated && !s.terminated);
            assert_eq!(s.info.termination, Some(Termination::TimeLimit));
            assert!((s.info.t_s - 2.0).abs() < 1e-9);
            break;
        }
        obs = s.obs;
        info = s.info;
    }
    // Stepping a finished episode is an error, not a panic.
    assert!(matches!(env.step(0.0), Err(EnvError::EpisodeOver("time_limit"))));
}

#[test]
fn a_nan_action_is_rejected() {
    let mut env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    env.reset(0);
    assert!(matches!(env.step(f64::NAN), Err(EnvError::BadAction { .. })));
    // The env still works after the bad call.
    assert!(env.step(0.0).is_ok());
}

#[test]
fn observation_sees_the_road_ahead() {
    let mut env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    let (obs, _) = env.reset(0);
    // Straight ahead on the 1 m road: the centre column is passable, the
    // outer columns are not.
    for row in 0..41 {
        assert_eq!(obs.grid[row * 41 + 20], 1.0, "row {row}");
        assert_eq!(obs.grid[row * 41], -1.0, "row {row}");
        assert_eq!(obs.grid[row * 41 + 40], -1.0, "row {row}");
    }
    // s_B: speed is 25 km/h, previous action 0.
    assert!((obs.s_b[1] - 6.944).abs() < 0.01);
    assert_eq!(obs.s_b[0], 0.0);
}

#[test]
fn reward_follows_the_papers_c1_steps_on_training() {
    let mut env = Env::new(builtin("training").unwrap(), EnvParams::default(), Scenario::None).unwrap();
    let mut c = lane_keeper(&env);
    let (mut obs, mut info) = env.reset(0);
    for _ in 0..50 {
        let s = env.step(c.act(&obs, &info)).unwrap();
        if s.terminated {
            break;
        }
        let d = s.info.distance_m;
        let expect = match d {
            d if d <= 5.0 => 0.0,
            d if d <= 10.0 => 0.2,
            d if d <= 15.0 => 0.4,
            _ => 0.6,
        };
        assert!((s.reward - expect).abs() < 1e-12, "d = {d}: reward {}", s.reward);
        obs = s.obs;
        info = s.info;
    }
}

#[test]
fn the_body_clears_a_low_kerb_but_not_a_tall_one() {
    // A block over y ∈ [0.1, 0.5] at x = 30: it overlaps the 0.3 m body's
    // footprint but not the tyre strip on y = 0.
    let kerb = |h: f64| format!(r#"{{"polygon_m": [[30, 0.1], [31, 0.1], [31, 0.5], [30, 0.5]], "height_m": {h}}}"#);
    let (low, _) = run(road_with(&kerb(0.2), ""), Scenario::None, 0);
    assert_eq!(low.termination, Termination::Finished, "{low:?}");
    let (tall, _) = run(road_with(&kerb(0.5), ""), Scenario::None, 0);
    assert_eq!(tall.termination, Termination::Collided, "{tall:?}");
}

/// A straight 1 m road banked `bank_deg` (rising to the left) from x = 10 m.
fn banked_road(bank_deg: f64) -> Terrain {
    let json = format!(
        r#"{{"version": 1, "name": "banked", "pieces": [
            {{"kind": "road", "centerline_m": [[-3, 0, 3], [10.25, 0, 3]], "width_m": 1.0}},
            {{"kind": "road", "centerline_m": [[9.75, 0, 3], [103, 0, 3]], "width_m": 1.0, "bank_deg": {bank_deg}}}],
          "obstacles": [], "start": {{"x_m": 0, "y_m": 0}}, "finish_x_m": 100, "time_limit_s": 20}}"#
    );
    Terrain::from_json(&json).unwrap()
}

#[test]
fn roll_is_measured_from_the_vertical_so_the_lean_pid_holds_a_banked_road() {
    // Started upright on the surface: on level ground that reads 0; on a
    // 6° bank rising to the left it is 6° right of vertical (positive roll).
    let mut level = Env::new(banked_road(0.0), EnvParams::default(), Scenario::None).unwrap();
    assert_eq!(level.reset(0).0.s_b[5], 0.0);
    let spec = r#"{"version": 1, "name": "bank", "pieces": [
        {"kind": "road", "centerline_m": [[-3, 0, 3], [103, 0, 3]], "width_m": 1.0, "bank_deg": 6.0}],
      "obstacles": [], "start": {"x_m": 0, "y_m": 0}, "finish_x_m": 100, "time_limit_s": 20}"#;
    let mut banked = Env::new(Terrain::from_json(spec).unwrap(), EnvParams::default(), Scenario::None).unwrap();
    let roll = banked.reset(0).0.s_b[5] as f64;
    assert!((roll - 6f64.to_radians()).abs() < 1e-6, "roll {roll} rad");
    // The lane keeper balances on that roll: onto the bank at 10 m it
    // leans into the slope and stays on the road to the finish.
    let (out, _) = run(banked_road(6.0), Scenario::None, 0);
    assert_eq!(out.termination, Termination::Finished, "{out:?}");
    let worst = out.trace.iter().filter(|r| r.x_m > 20.0).map(|r| r.y_m.abs()).fold(0.0, f64::max);
    assert!(worst < 0.25, "lateral excursion on the bank {worst} m");
}

#[test]
fn riding_onto_a_bank_keeps_the_lean_from_the_vertical_and_moves_the_lean_off_the_road() {
    // Upright and straight onto a 6° bank at x = 10 m: a rigid bike does not
    // turn with the road, so the roll it measures (from the vertical) runs
    // on smoothly, while its lean off the surface (the model's roll) steps
    // by 6° to the uphill side (negative: left).
    let mut env = Env::new(banked_road(6.0), EnvParams::default(), Scenario::None).unwrap();
    let mut c = lane_keeper(&env);
    let (mut obs, mut info) = env.reset(0);
    let (mut worst_measured_step, mut model_step) = (0.0f64, 0.0f64);
    while info.rear_contact_m.x < 12.0 {
        let (roll_measured, roll_model) = (obs.s_b[5] as f64, info.bike.roll_rad);
        let r = env.step(c.act(&obs, &info)).unwrap();
        assert!(r.info.termination.is_none(), "{:?}", r.info.termination);
        worst_measured_step = worst_measured_step.max((r.obs.s_b[5] as f64 - roll_measured).abs());
        if (model_step.abs()) < (r.info.bike.roll_rad - roll_model).abs() {
            model_step = r.info.bike.roll_rad - roll_model;
        }
        (obs, info) = (r.obs, r.info);
    }
    assert!(worst_measured_step < 0.5f64.to_radians(), "measured roll jumped {worst_measured_step} rad in one step");
    assert!((model_step + 6f64.to_radians()).abs() < 0.5f64.to_radians(), "lean off the road stepped {model_step} rad");
}

/// Steers like the lane keeper for `good_steps`, then gives `bad`.
struct GoesBad {
    inner: LaneKeeper,
    good_steps: u64,
    bad: f64,
}

impl Controller for GoesBad {
    fn name(&self) -> &str {
        "goes-bad"
    }
    fn act(&mut self, obs: &Observation, info: &StepInfo) -> f64 {
        if info.steps >= self.good_steps {
            self.bad
        } else {
            self.inner.act(obs, info)
        }
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
}

#[test]
fn an_actor_that_outputs_nan_ends_the_run_as_a_bad_action_not_as_steering_straight() {
    // On the straight runway "0 N m" would finish; a NaN must not.
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut env = Env::new(builtin("straight").unwrap(), EnvParams::default(), Scenario::None).unwrap();
        let mut c = GoesBad { inner: lane_keeper(&env), good_steps: 10, bad };
        let out = run_episode(&mut env, &mut c, 0, true).unwrap();
        assert_eq!(out.termination, Termination::BadAction, "{bad}: {out:?}");
        assert!(!out.completed);
        assert_eq!(out.steps, 10, "it ends at the first bad torque");
        assert_eq!(out.trace.len(), 11, "the initial state and the 10 good steps");
        assert_eq!(Termination::BadAction.as_str(), "bad_action");
    }
}

#[test]
fn a_platform_raised_half_a_metre_above_the_road_ends_the_run_as_hit_step() {
    let raised = |dz: f64| {
        road_with(
            "",
            &format!(
                r#", {{"kind": "platform", "z_m": {}, "polygon_m": [[30, -1], [34, -1], [34, 1], [30, 1]]}}"#,
                3.0 + dz
            ),
        )
    };
    let (out, _) = run(raised(0.5), Scenario::None, 0);
    assert_eq!(out.termination, Termination::HitStep, "{out:?}");
    // The front wheel meets the face at x = 30 m, a wheelbase (≈ 1.5 m) ahead of the rear contact.
    assert!(out.distance_m > 27.5 && out.distance_m < 30.0, "hit at {} m", out.distance_m);
    // A 5 cm plate is rolled over.
    let (low, _) = run(raised(0.05), Scenario::None, 0);
    assert_eq!(low.termination, Termination::Finished, "{low:?}");
}

#[test]
fn riding_off_a_raised_road_onto_a_lower_platform_is_a_fall() {
    // The road runs 1 m above a platform it overlaps from x = 29.5 m: past
    // the road's end at 30 m the wheels drop 1 m.
    let json = r#"{"version": 1, "name": "drop", "pieces": [
        {"kind": "road", "centerline_m": [[-3, 0, 4], [30, 0, 4]], "width_m": 1.0},
        {"kind": "platform", "z_m": 3, "polygon_m": [[29.5, -1], [110, -1], [110, 1], [29.5, 1]]}],
      "obstacles": [], "start": {"x_m": 0, "y_m": 0}, "finish_x_m": 100, "time_limit_s": 20}"#;
    let (out, _) = run(Terrain::from_json(json).unwrap(), Scenario::None, 0);
    assert_eq!(out.termination, Termination::FellOff, "{out:?}");
    assert!(out.distance_m > 27.5 && out.distance_m < 30.0, "fell at {} m", out.distance_m);
}

#[test]
fn a_road_raised_by_an_edit_warns_and_ends_the_run_where_it_starts() {
    use sttw_core::terrain::edit::{apply, Edit};
    let base = road_with("", r#", {"kind": "road", "centerline_m": [[29.5, 0, 3], [103, 0, 3]], "width_m": 1.0}"#);
    assert!(base.height_steps(EnvParams::default().max_step_m).is_empty());
    let edit: Edit =
        serde_json::from_str(r#"{"op": "set", "kind": "piece", "index": 1, "field": "z_m", "value": 50}"#).unwrap();
    let raised = apply(&base, &edit).expect("a step is a warning, not a refusal");
    let steps = raised.height_steps(EnvParams::default().max_step_m);
    assert_eq!(steps.len(), 1, "{steps:?}");
    assert!((steps[0].step_m - 47.0).abs() < 1e-6 && steps[0].high_piece == 1, "{steps:?}");
    let (out, _) = run(raised, Scenario::None, 0);
    assert_eq!(out.termination, Termination::HitStep, "{out:?}");
}

#[test]
fn a_negative_max_step_is_refused() {
    let params = EnvParams { max_step_m: -0.1, ..EnvParams::default() };
    assert!(matches!(
        Env::new(builtin("straight").unwrap(), params, Scenario::None),
        Err(EnvError::BadParam { field: "max_step_m", .. })
    ));
}
