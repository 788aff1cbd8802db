//! `Playground`: the page's session ([`PageSession`]: the environment, a
//! controller, the episode's record, a ghost) bound for JavaScript. Each
//! method turns JavaScript values into Rust ones, calls the session or the
//! core, and hands back a typed value (an object, an array, a number):
//! nothing here keeps state of its own or decides a rule.

use crate::js::{js_err, to_js};
use serde::Serialize;
use sttw_core::controllers::CONTROLLERS;
use sttw_core::env::{Scenario, StepInfo};
use sttw_core::planning::{narrow_lane, FreeSpaceParams};
use sttw_core::terrain::edit::{self, Edit};
use sttw_core::terrain::{builtin, generate, Terrain, BUILTIN_NAMES};
use sttw_render::mesh::colour;
use sttw_render::page_session::{seed_matters, PageSession, PICK_REACH_PX, SCENARIOS};
use sttw_render::snapshot::CellClass;
use wasm_bindgen::prelude::*;

/// A step in the runway as the editor lists it: where, how high, and the
/// core's sentence for a person.
#[derive(Debug, Clone, PartialEq, Serialize)]
struct HeightStepNote {
    message: String,
    step_m: f64,
    x_m: f64,
    y_m: f64,
    low_piece: usize,
    high_piece: usize,
}

/// A runway with no lane the bike fits from the start to the finish, as the
/// editor warns of it: the core's sentence and where the lane ends.
#[derive(Debug, Clone, PartialEq, Serialize)]
struct NarrowLaneNote {
    message: String,
    reached_x_m: f64,
}

/// What the views draw besides the runway and the bike, for the legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
struct MarkCounts {
    fail: usize,
    step: usize,
    plan_points: usize,
}

/// The simulation side of the page.
#[wasm_bindgen]
pub struct Playground {
    session: PageSession,
}

impl Playground {
    /// The playground on `terrain` with the PID controller (Rust callers).
    pub fn with_terrain(terrain: Terrain) -> Result<Self, String> {
        Ok(Self { session: PageSession::with_terrain(terrain)? })
    }

    /// The session it binds (the renderer reads the scene from it).
    pub fn session(&self) -> &PageSession {
        &self.session
    }

    pub fn session_mut(&mut self) -> &mut PageSession {
        &mut self.session
    }

    /// The last step's info (Rust callers: exact values).
    pub fn info(&self) -> &StepInfo {
        self.session.info()
    }
}

fn edit_of(value: JsValue) -> Result<Edit, JsValue> {
    serde_wasm_bindgen::from_value(value).map_err(|e| js_err(format!("bad edit: {e}")))
}

#[wasm_bindgen]
impl Playground {
    /// The playground on the training terrain with the PID controller.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Result<Playground, JsValue> {
        Ok(Self { session: PageSession::new().map_err(js_err)? })
    }

    /// Names of the built-in terrains.
    pub fn builtin_names() -> Result<JsValue, JsValue> {
        to_js(&BUILTIN_NAMES)
    }

    /// The editable fields: `[{name, label, unit}]` (the core's table).
    pub fn edit_fields() -> Result<JsValue, JsValue> {
        to_js(&edit::EDIT_FIELDS)
    }

    /// The controllers that can be picked: the core's registry,
    /// `[{name, label, needs_actor, plans}]`.
    pub fn controllers() -> Result<JsValue, JsValue> {
        to_js(&CONTROLLERS)
    }

    /// The scenarios in the paper's order: `[{name, short, label, title}]`.
    pub fn scenarios() -> Result<JsValue, JsValue> {
        to_js(&SCENARIOS)
    }

    /// The sensor grid's colours as the views draw them, 0–255 RGB, by
    /// [`Playground::grid_classes`]' class: passable, blocked, hidden.
    pub fn grid_class_colours() -> Result<JsValue, JsValue> {
        let rgb = |c: [f32; 4]| c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
        to_js(&[rgb(colour::PASSABLE), rgb(colour::BLOCKED), rgb(colour::HIDDEN)].map(|c| [c[0], c[1], c[2]]))
    }

    /// Pixels of reach a click has for picking obstacles ([`PICK_REACH_PX`]).
    pub fn pick_reach_px() -> f64 {
        PICK_REACH_PX
    }

    /// Loads a terrain from its JSON text; on error the message names the
    /// field and the current terrain stays.
    pub fn load_terrain(&mut self, json_text: &str) -> Result<(), JsValue> {
        let t = Terrain::from_json(json_text).map_err(js_err)?;
        self.session.install(t).map_err(js_err)
    }

    pub fn load_builtin(&mut self, name: &str) -> Result<(), JsValue> {
        let t = builtin(name).map_err(js_err)?;
        self.session.install(t).map_err(js_err)
    }

    /// A procedurally generated terrain (difficulty in [0, 1]).
    pub fn load_generated(&mut self, seed: u64, difficulty: f64) -> Result<(), JsValue> {
        self.session.install(generate(seed, difficulty.clamp(0.0, 1.0))).map_err(js_err)
    }

    /// The current terrain as JSON text (the file the native CLI reads).
    pub fn terrain_json(&self) -> String {
        self.session.terrain().to_json()
    }

    /// The editable items of the terrain (see `edit::describe`).
    pub fn describe_terrain(&self) -> Result<JsValue, JsValue> {
        to_js(&edit::describe(self.session.terrain()))
    }

    /// Applies one edit (`{op: …}`, the core's `Edit`); the episode
    /// restarts on the edited terrain. Returns the item it added
    /// (`{kind, index}`) or `null`. On error nothing changes and the
    /// message says why.
    pub fn edit_terrain(&mut self, edit: JsValue) -> Result<JsValue, JsValue> {
        let added = self.session.edit(&edit_of(edit)?).map_err(js_err)?;
        to_js(&added)
    }

    /// Shows `edit` applied without driving it (a drag in progress); on
    /// error the last good preview stays and the message says which rule
    /// refused it.
    pub fn preview_edit(&mut self, edit: JsValue) -> Result<(), JsValue> {
        self.session.preview_edit(&edit_of(edit)?).map_err(js_err)
    }

    /// The terrain drawn now (a drag's preview while one is shown), as the
    /// terrain file's object.
    pub fn display_terrain(&self) -> Result<JsValue, JsValue> {
        to_js(self.session.display_terrain().spec())
    }

    /// Drops a drag's preview (the drag was refused or cancelled).
    pub fn end_preview(&mut self) {
        self.session.end_preview();
    }

    /// Where pieces meet with a step a wheel cannot roll over (the
    /// environment's `max_step_m`): `[{message, step_m, x_m, y_m,
    /// low_piece, high_piece}]`, empty when there is none.
    pub fn height_steps(&self) -> Result<JsValue, JsValue> {
        let s = &self.session;
        let steps: Vec<_> = s
            .terrain()
            .height_steps(s.env().params().max_step_m)
            .into_iter()
            .map(|h| HeightStepNote {
                message: h.message(),
                step_m: h.step_m,
                x_m: h.x_m,
                y_m: h.y_m,
                low_piece: h.low_piece,
                high_piece: h.high_piece,
            })
            .collect();
        to_js(&steps)
    }

    /// Whether a lane the bike fits joins the start to the finish (the
    /// planners' free space, `sttw_core::planning::narrow_lane`): `null`
    /// when one does, else `{message, reached_x_m}`.
    pub fn narrow_lane(&self) -> Result<JsValue, JsValue> {
        let note = narrow_lane(self.session.terrain(), &FreeSpaceParams::default())
            .map(|n| NarrowLaneNote { message: n.message(), reached_x_m: n.reached_x_m });
        to_js(&note)
    }

    /// How many failure and step marks the views draw, and the points of a
    /// baseline's plan (0: none is drawn): `{fail, step, plan_points}`.
    pub fn mark_counts(&self) -> Result<JsValue, JsValue> {
        let s = &self.session;
        to_js(&MarkCounts {
            fail: s.fail_marks().len(),
            step: s.step_marks().len(),
            plan_points: s.planned_path().len(),
        })
    }

    /// A second controller (`pid`, `td3`, `apf`, …) drives the same terrain
    /// and seed as a ghost; `""` or `none` removes it.
    pub fn set_ghost(&mut self, name: &str) -> Result<(), JsValue> {
        let name = (!name.is_empty() && name != "none").then_some(name);
        self.session.set_ghost(name).map_err(js_err)
    }

    /// `runs` seeded runs (seeds `seed` …) of controller `name` under
    /// `scenario` on this terrain, for the page's worker: `{deterministic,
    /// runs: [{seed, completed, termination, distance_m, sim_time_s, x_m,
    /// y_m, feature}]}`; a deterministic cell (no seed changes its run)
    /// holds one run, with the first seed.
    pub fn evaluate(&self, name: &str, scenario: &str, runs: u64, seed: u64) -> Result<JsValue, JsValue> {
        let scenario = scenario.parse::<Scenario>().map_err(js_err)?;
        to_js(&self.session.evaluate(name, scenario, runs, seed).map_err(js_err)?)
    }

    /// The item under map point (x, y): `{kind, index}` or `null`. An
    /// obstacle within `reach_m` of the point is picked before the piece
    /// under it.
    pub fn pick(&self, x_m: f64, y_m: f64, reach_m: f64) -> Result<JsValue, JsValue> {
        to_js(&self.session.pick(x_m, y_m, reach_m))
    }

    /// Picks the controller by name (`pid`, `td3`, `apf`, `ryou`, `rrt`).
    /// A planner that finds no path is no error: it drives its partial path
    /// and `state().plan_error` says why.
    pub fn set_controller(&mut self, name: &str) -> Result<(), JsValue> {
        self.session.set_controller(name).map_err(js_err)
    }

    /// Loads an ONNX actor (checked: inputs grid [1,1,41,41] and state
    /// [1,10], output [1,1]) and drives with it.
    pub fn load_actor(&mut self, onnx: &[u8]) -> Result<(), JsValue> {
        self.session.load_actor(onnx).map_err(js_err)
    }

    pub fn has_actor(&self) -> bool {
        self.session.actor_onnx().is_some()
    }

    /// `none`, `actuator`, `force` or `perception` (§5.2).
    pub fn set_scenario(&mut self, name: &str) -> Result<(), JsValue> {
        let scenario = name.parse::<Scenario>().map_err(js_err)?;
        self.session.set_scenario(scenario).map_err(js_err)
    }

    /// Starts a new episode; the seed drives the scenario's noise and
    /// RRT*'s samples (a new seed plans it again, as `sttw run --seed`).
    pub fn reset(&mut self, seed: u64) {
        self.session.reset(seed);
    }

    /// Advances up to `n` control steps (stops at the episode's end);
    /// returns the steps taken. An environment error is thrown (the page
    /// shows it), never dropped.
    pub fn step(&mut self, n: u32) -> Result<u32, JsValue> {
        self.session.step(n).map_err(js_err)
    }

    /// A hand pushing the bike: a lateral force (N, positive to its right)
    /// added to every step from now on, as scenario II's force enters it,
    /// until set to 0 or the episode is reset.
    pub fn set_push_force_n(&mut self, force_n: f64) {
        self.session.set_push_force_n(force_n);
    }

    /// The hand's push now, N.
    pub fn push_force_n(&self) -> f64 {
        self.session.push_force_n()
    }

    /// Turbo: runs to the episode's end without drawing; returns the steps taken.
    pub fn run(&mut self) -> Result<u32, JsValue> {
        self.session.run().map_err(js_err)
    }

    /// The episode's state: time, distance, termination (and whether the
    /// views draw it as a fall), angles (the bike's convention: positive
    /// lean and steer to the right), the torque, reward and return; for a
    /// baseline its K_rid and, when its planner found no path, why
    /// (`plan_error`); the ghost's run.
    pub fn state(&self) -> Result<JsValue, JsValue> {
        to_js(&self.session.readout())
    }

    /// The 41 × 41 grid the agent sees now (row-major, ±1).
    pub fn grid(&self) -> Vec<f32> {
        self.session.grid().to_vec()
    }

    /// The grid as drawn: 0 passable, 1 blocked, 2 hidden by an occluder.
    pub fn grid_classes(&self) -> Vec<u8> {
        self.session
            .snapshot()
            .cells
            .iter()
            .map(|c| match c.class {
                CellClass::Passable => 0,
                CellClass::Blocked => 1,
                CellClass::Hidden => 2,
            })
            .collect()
    }

    /// The episode's trace from step `from` on: `[{t_s, steer_rad,
    /// roll_rad, yaw_rad, torque_nm, speed_mps, reward, lateral_force_n}]`
    /// (named fields; the page never counts columns).
    pub fn trace_since(&self, from: usize) -> Result<JsValue, JsValue> {
        to_js(self.session.trace_since(from))
    }

    /// Marks where runs failed: `xy` holds x, y pairs (map frame, m), drawn
    /// on the surface there (the floor off the runway).
    pub fn set_fail_marks(&mut self, xy: &[f32]) {
        self.session.set_fail_marks(xy);
    }

    /// How many failure marks the views draw (they go when the controller
    /// or the terrain changes).
    pub fn fail_mark_count(&self) -> usize {
        self.session.fail_marks().len()
    }

    /// Whether runs of `controller` under `scenario` differ from seed to
    /// seed (the scenario's noise, RRT*'s samples); an unknown scenario is
    /// an error.
    pub fn seed_matters(controller: &str, scenario: &str) -> Result<bool, JsValue> {
        let scenario = scenario.parse::<Scenario>().map_err(js_err)?;
        Ok(seed_matters(controller, scenario))
    }

    /// Steps of the episode recorded for replay (the start is step 0).
    pub fn recorded_steps(&self) -> usize {
        self.session.recorded_steps()
    }

    /// Shows recorded step `step` in the 3D and top views instead of the
    /// present (past the last: the last); `undefined` shows the present.
    /// Returns the step shown. Stepping or a reset ends the replay.
    pub fn set_replay_step(&mut self, step: Option<u32>) -> Option<u32> {
        let shown = self.session.set_replay(step.map(|k| k as usize));
        shown.map(|k| u32::try_from(k).unwrap_or(u32::MAX))
    }

    /// The recorded step the views show; `undefined` while they show the present.
    pub fn replay_step(&self) -> Option<u32> {
        self.session.replay_step().map(|k| u32::try_from(k).unwrap_or(u32::MAX))
    }

    /// What the replay shows: `{step, recorded, t_s, distance_m, x_m, y_m,
    /// front_x_m, front_y_m, lean_rad, speed_mps, termination}`, or `null`
    /// while the views show the present.
    pub fn replay_state(&self) -> Result<JsValue, JsValue> {
        to_js(&self.session.replay_readout())
    }

    /// Control period, s (25 Hz, §4.3).
    pub fn control_dt_s(&self) -> f64 {
        self.session.env().params().control_dt_s()
    }

    /// Mean time of one actor inference on the current observation, µs
    /// (`n` runs, timed with the JS clock); errors when no actor is loaded.
    pub fn actor_infer_us(&self, n: u32) -> Result<f64, JsValue> {
        let ms = self.session.time_actor(n, js_sys::Date::now).map_err(js_err)?;
        Ok(ms * 1000.0)
    }
}
