//! `Playground`: the environment, a controller and the episode's record,
//! bound for JavaScript. Every rule lives in the core; this file only
//! converts arguments and results.

use super::edit::{self, Edit, ItemKind};
use crate::control::{Controller, LaneKeeper, LeanPid, OnnxActor, PurePursuitParams};
use crate::env::observation::GRID_LEN;
use crate::env::{Env, EnvParams, Observation, Scenario, StepInfo};
use crate::planning::{baseline_controller, paper_k_rid, plan_baseline, Planner, PlannerParams, BASELINE_LOOKAHEAD_M};
use crate::render::snapshot::{self, CellClass, Snapshot};
use crate::terrain::{builtin, generate, Terrain, BUILTIN_NAMES};
use glam::Vec3;
use serde_json::json;
use wasm_bindgen::prelude::*;

/// Most trail points kept (one per control step).
const TRAIL_MAX: usize = 20_000;
/// `run()` stops after this many steps even if the episode goes on.
const RUN_MAX_STEPS: u32 = 1_000_000;

/// Controllers the page can pick: the lane-keeping PID, the TD3 actor, and
/// the classical baselines of §5.3 (a global plan + pure pursuit + the lean
/// PID, exactly as `sttw run --controller apf|ryou|rrt` and `sttw table2`).
const CONTROLLERS: [&str; 5] = ["pid", "td3", "apf", "ryou", "rrt"];

/// What a baseline's planner gave, for the readout and the views.
#[derive(Debug, Clone)]
struct PlanNote {
    /// Table 2's gain for this terrain and planner, deg/m.
    k_rid_deg_per_m: f64,
    /// Why the planner found no path (the robot then drives the partial
    /// path, or the line ahead): the planner's own message.
    error: Option<String>,
    /// The path followed, on the surface (map frame), without the run-out.
    path: Vec<Vec3>,
}

/// A picked controller, with its plan when it is a baseline.
struct Picked {
    controller: Box<dyn Controller>,
    plan: Option<PlanNote>,
}

fn js_err(msg: impl std::fmt::Display) -> JsValue {
    JsValue::from_str(&msg.to_string())
}

/// Plans with `planner` on the whole map of `env`'s terrain (RRT* with
/// seed 0, as `sttw table2`) and follows the result with Table 2's K_rid.
fn make_baseline(planner: Planner, env: &Env) -> Picked {
    let terrain = env.terrain();
    let plan = plan_baseline(planner, terrain, &PlannerParams::default());
    let k_rid_deg_per_m = paper_k_rid(terrain.name(), planner);
    let controller = baseline_controller(&plan, k_rid_deg_per_m, PurePursuitParams { lookahead_m: BASELINE_LOOKAHEAD_M });
    // The last point is the straight run-out past the path's end: not drawn.
    let planned = &plan.followed[..plan.followed.len().saturating_sub(1)];
    let mut z_m = terrain.surface_at(terrain.start().x_m, terrain.start().y_m).map_or(0.0, |s| s.z_m);
    let path = planned
        .iter()
        .map(|p| {
            z_m = terrain.surface_at(p.x, p.y).map_or(z_m, |s| s.z_m);
            Vec3::new(p.x as f32, p.y as f32, z_m as f32)
        })
        .collect();
    let error = plan.result.as_ref().err().map(|e| {
        let follows = if e.partial_path().len() >= 2 { "the partial path" } else { "the line ahead" };
        format!("{}: no path ({e}); following {follows}", planner.as_str())
    });
    Picked { controller: Box::new(controller), plan: Some(PlanNote { k_rid_deg_per_m, error, path }) }
}

/// `start` is the episode's first info (the PID keeps the lane straight
/// ahead of the start pose, wherever the bike is when it is picked).
fn make_controller(name: &str, env: &Env, start: &StepInfo, actor_onnx: Option<&[u8]>) -> Result<Picked, String> {
    let plain = |controller: Box<dyn Controller>| Picked { controller, plan: None };
    match name {
        "pid" => Ok(plain(Box::new(LaneKeeper::from_start(start, LeanPid::new(Default::default()))))),
        "td3" => {
            let bytes = actor_onnx.ok_or("no TD3 actor is loaded: the page loads models/td3_actor.onnx when it exists, or drop an .onnx file on the page")?;
            Ok(plain(Box::new(OnnxActor::from_bytes(bytes).map_err(|e| e.to_string())?)))
        }
        other => match Planner::from_name(other) {
            Some(planner) => Ok(make_baseline(planner, env)),
            None => Err(format!("unknown controller `{other}`; known: {}", CONTROLLERS.join(", "))),
        },
    }
}

/// The simulation side of the page.
#[wasm_bindgen]
pub struct Playground {
    terrain: Terrain,
    unoccluded: Terrain,
    /// Bumped whenever the terrain changes (the renderer rebuilds its mesh).
    generation: u64,
    env: Env,
    /// The first info of every episode on this terrain (the start pose).
    start: StepInfo,
    scenario: Scenario,
    seed: u64,
    controller_name: String,
    controller: Box<dyn Controller>,
    /// The baseline's plan (re-planned whenever the terrain changes).
    plan: Option<PlanNote>,
    actor_onnx: Option<Vec<u8>>,
    obs: Observation,
    info: StepInfo,
    reward: f64,
    episode_return: f64,
    trail: Vec<Vec3>,
    /// Per step: t, steer, roll, yaw (rad), applied torque (N m): the plots.
    trace: Vec<[f64; 5]>,
}

impl Playground {
    fn with_terrain(terrain: Terrain) -> Result<Self, String> {
        let env = Env::new(terrain.clone(), EnvParams::default(), Scenario::None).map_err(|e| e.to_string())?;
        // A new environment is reset: its info is the start's.
        let start = *env.info();
        let Picked { controller, plan } = make_controller("pid", &env, &start, None)?;
        let (obs, info) = env.clone().reset(0);
        let mut pg = Self {
            unoccluded: snapshot::unoccluded(&terrain),
            terrain,
            generation: 0,
            env,
            start,
            scenario: Scenario::None,
            seed: 0,
            controller_name: "pid".into(),
            controller,
            plan,
            actor_onnx: None,
            obs,
            info,
            reward: 0.0,
            episode_return: 0.0,
            trail: Vec::new(),
            trace: Vec::new(),
        };
        pg.reset(0);
        Ok(pg)
    }

    /// Swaps in a validated terrain: a new environment, the same controller
    /// choice (a planner plans again on the new map), a fresh episode with
    /// the current seed.
    fn install(&mut self, terrain: Terrain) -> Result<(), String> {
        let env = Env::new(terrain.clone(), EnvParams::default(), self.scenario).map_err(|e| e.to_string())?;
        self.start = *env.info();
        self.env = env;
        self.unoccluded = snapshot::unoccluded(&terrain);
        self.terrain = terrain;
        self.generation += 1;
        let name = self.controller_name.clone();
        let picked = match make_controller(&name, &self.env, &self.start, self.actor_onnx.as_deref()) {
            Ok(p) => p,
            Err(_) => {
                self.controller_name = "pid".into();
                make_controller("pid", &self.env, &self.start, None)?
            }
        };
        self.use_controller(picked);
        self.reset(self.seed);
        Ok(())
    }

    fn use_controller(&mut self, picked: Picked) {
        self.controller = picked.controller;
        self.plan = picked.plan;
    }

    pub fn env(&self) -> &Env {
        &self.env
    }

    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    /// The last step's info (Rust callers: exact values, no JSON).
    pub fn info(&self) -> &StepInfo {
        &self.info
    }

    pub fn generation(&self) -> u64 {
        self.generation
    }

    pub fn trail(&self) -> &[Vec3] {
        &self.trail
    }

    /// The path a baseline follows (empty for the PID and the actor).
    pub fn planned_path(&self) -> &[Vec3] {
        self.plan.as_ref().map_or(&[], |p| &p.path[..])
    }

    /// The scene for the renderer.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot::capture(&self.env, &self.obs.grid, &self.unoccluded)
    }

    fn record(&mut self) {
        let (i, b) = (&self.info, &self.info.bike);
        self.trace.push([i.t_s, b.steer_rad, i.roll_from_vertical_rad, b.yaw_rad, i.applied_steer_torque_nm]);
        self.push_trail();
    }

    fn push_trail(&mut self) {
        if self.trail.len() < TRAIL_MAX {
            let p = self.info.rear_contact_m;
            self.trail.push(Vec3::new(p.x as f32, p.y as f32, self.info.surface_z_m as f32));
        }
    }

    fn done(&self) -> bool {
        self.info.termination.is_some()
    }
}

#[wasm_bindgen]
impl Playground {
    /// The playground on the training terrain with the PID controller.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Result<Playground, JsValue> {
        let terrain = builtin("training").map_err(js_err)?;
        Self::with_terrain(terrain).map_err(js_err)
    }

    /// Names of the built-in terrains (JSON array).
    pub fn builtin_names() -> String {
        serde_json::to_string(&BUILTIN_NAMES).unwrap_or_default()
    }

    /// Controllers that can be picked (JSON array).
    pub fn controller_names() -> String {
        serde_json::to_string(&CONTROLLERS).unwrap_or_default()
    }

    /// Loads a terrain from its JSON text; on error the message names the
    /// field and the current terrain stays.
    pub fn load_terrain(&mut self, json_text: &str) -> Result<(), JsValue> {
        let t = Terrain::from_json(json_text).map_err(js_err)?;
        self.install(t).map_err(js_err)
    }

    pub fn load_builtin(&mut self, name: &str) -> Result<(), JsValue> {
        let t = builtin(name).map_err(js_err)?;
        self.install(t).map_err(js_err)
    }

    /// A procedurally generated terrain (difficulty in [0, 1]).
    pub fn load_generated(&mut self, seed: u64, difficulty: f64) -> Result<(), JsValue> {
        self.install(generate(seed, difficulty.clamp(0.0, 1.0))).map_err(js_err)
    }

    /// The current terrain as JSON (the native CLI reads the same file).
    pub fn terrain_json(&self) -> String {
        self.terrain.to_json()
    }

    /// The editable items of the terrain (JSON, see `edit::describe`).
    pub fn describe_terrain(&self) -> String {
        edit::describe(&self.terrain).to_string()
    }

    /// Applies one edit (JSON `{"op": …}`); the episode restarts on the
    /// edited terrain. On error nothing changes and the message says why.
    pub fn edit_terrain(&mut self, edit_json: &str) -> Result<(), JsValue> {
        let e: Edit = serde_json::from_str(edit_json).map_err(|e| js_err(format!("bad edit: {e}")))?;
        let t = edit::apply(&self.terrain, &e).map_err(js_err)?;
        self.install(t).map_err(js_err)
    }

    /// The item under map point (x, y): `{"kind", "index"}` JSON or `null`.
    pub fn pick(&self, x_m: f64, y_m: f64) -> String {
        match edit::pick(&self.terrain, x_m, y_m) {
            Some((kind, index)) => json!({"kind": kind, "index": index}).to_string(),
            None => "null".into(),
        }
    }

    /// Picks the controller by name (`pid`, `td3`, `apf`, `ryou`, `rrt`).
    /// A planner that finds no path is no error: it drives its partial path
    /// and `state().plan_error` says why.
    pub fn set_controller(&mut self, name: &str) -> Result<(), JsValue> {
        let picked = make_controller(name, &self.env, &self.start, self.actor_onnx.as_deref()).map_err(js_err)?;
        self.use_controller(picked);
        self.controller_name = name.to_string();
        self.reset(self.seed);
        Ok(())
    }

    /// Loads an ONNX actor (checked: inputs grid [1,1,41,41] and state
    /// [1,10], output [1,1]) and drives with it.
    pub fn load_actor(&mut self, onnx: &[u8]) -> Result<(), JsValue> {
        let actor = OnnxActor::from_bytes(onnx).map_err(js_err)?;
        self.actor_onnx = Some(onnx.to_vec());
        self.use_controller(Picked { controller: Box::new(actor), plan: None });
        self.controller_name = "td3".into();
        self.reset(self.seed);
        Ok(())
    }

    pub fn has_actor(&self) -> bool {
        self.actor_onnx.is_some()
    }

    /// `none`, `actuator`, `force` or `perception` (§5.2).
    pub fn set_scenario(&mut self, name: &str) -> Result<(), JsValue> {
        let s = match name {
            "none" => Scenario::None,
            "actuator" => Scenario::Actuator,
            "force" => Scenario::Force,
            "perception" => Scenario::Perception,
            other => return Err(js_err(format!("unknown scenario `{other}`; known: none, actuator, force, perception"))),
        };
        self.scenario = s;
        let t = self.terrain.clone();
        self.install(t).map_err(js_err)
    }

    /// Starts a new episode; the seed drives the scenario's noise.
    pub fn reset(&mut self, seed: u64) {
        self.seed = seed;
        let (obs, info) = self.env.reset(seed);
        self.controller.reset();
        self.obs = obs;
        self.info = info;
        self.reward = 0.0;
        self.episode_return = 0.0;
        self.trail.clear();
        self.trace.clear();
        self.record();
    }

    /// Advances up to `n` control steps (stops at the episode's end);
    /// returns the steps taken.
    pub fn step(&mut self, n: u32) -> u32 {
        let mut taken = 0;
        while taken < n && !self.done() {
            let a = self.controller.act(&self.obs, &self.info);
            let Ok(r) = self.env.step(if a.is_finite() { a } else { 0.0 }) else { break };
            self.obs = r.obs;
            self.info = r.info;
            self.reward = r.reward;
            self.episode_return += r.reward;
            self.record();
            taken += 1;
        }
        taken
    }

    /// Turbo: runs to the episode's end without drawing; returns the steps taken.
    pub fn run(&mut self) -> u32 {
        self.step(RUN_MAX_STEPS)
    }

    /// The episode's state (JSON): time, distance, termination, angles
    /// (the bike's convention: positive lean and steer to the right), the
    /// torque, reward and return; for a baseline its K_rid and, when its
    /// planner found no path, why (`plan_error`).
    pub fn state(&self) -> String {
        let i = &self.info;
        let b = &i.bike;
        json!({
            "t_s": i.t_s,
            "steps": i.steps,
            "distance_m": i.distance_m,
            "max_distance_m": i.max_distance_m,
            "x_m": i.rear_contact_m.x,
            "y_m": i.rear_contact_m.y,
            "heading_rad": i.heading_rad,
            "termination": i.termination.map(|t| t.as_str()),
            "done": self.done(),
            "completed": i.termination.map(|t| t.as_str()) == Some("finished"),
            "lean_rad": i.roll_from_vertical_rad,
            "steer_rad": b.steer_rad,
            "yaw_rad": b.yaw_rad,
            "speed_mps": b.speed_mps,
            "torque_nm": i.applied_steer_torque_nm,
            "lateral_force_n": i.lateral_force_n,
            "reward": self.reward,
            "episode_return": self.episode_return,
            "controller": self.controller_name,
            "k_rid_deg_per_m": self.plan.as_ref().map(|p| p.k_rid_deg_per_m),
            "plan_error": self.plan.as_ref().and_then(|p| p.error.clone()),
            "scenario": self.scenario.as_str(),
            "seed": self.seed,
            "terrain": self.terrain.name(),
            "finish_x_m": self.terrain.finish_x_m(),
            "time_limit_s": self.env.time_limit_s(),
        })
        .to_string()
    }

    /// The 41 × 41 grid the agent sees now (row-major, ±1).
    pub fn grid(&self) -> Vec<f32> {
        self.obs.grid.to_vec()
    }

    /// The grid as drawn: 0 passable, 1 blocked, 2 hidden by an occluder.
    pub fn grid_classes(&self) -> Vec<u8> {
        self.snapshot()
            .cells
            .iter()
            .map(|c| match c.class {
                CellClass::Passable => 0,
                CellClass::Blocked => 1,
                CellClass::Hidden => 2,
            })
            .collect()
    }

    /// The episode's trace from step `from` on, flattened rows of
    /// (t_s, steer_rad, roll_rad, yaw_rad, torque_nm).
    pub fn trace_since(&self, from: usize) -> Vec<f64> {
        self.trace.get(from..).unwrap_or(&[]).iter().flatten().copied().collect()
    }

    /// Rows in the trace (the initial state and one per step).
    pub fn trace_len(&self) -> usize {
        self.trace.len()
    }

    /// Control period, s (25 Hz, §4.3).
    pub fn control_dt_s(&self) -> f64 {
        self.env.params().control_dt_s()
    }

    /// Cells of the grid (41 × 41).
    pub fn grid_len() -> usize {
        GRID_LEN
    }

    /// Mean time of one actor inference on the current observation, µs
    /// (`n` runs, timed with the JS clock); errors when no actor is loaded.
    pub fn actor_infer_us(&mut self, n: u32) -> Result<f64, JsValue> {
        let bytes = self.actor_onnx.as_deref().ok_or_else(|| js_err("no TD3 actor is loaded"))?;
        let mut actor = OnnxActor::from_bytes(bytes).map_err(js_err)?;
        let n = n.max(1);
        let t0 = js_sys::Date::now();
        for _ in 0..n {
            actor.torque_nm(&self.obs.grid, &self.obs.s_b).map_err(js_err)?;
        }
        Ok((js_sys::Date::now() - t0) * 1000.0 / n as f64)
    }

    /// Which item of the terrain a kind name means (for the page).
    pub fn item_kinds() -> String {
        serde_json::to_string(&[ItemKind::Piece, ItemKind::Obstacle, ItemKind::Terrain]).unwrap_or_default()
    }
}
