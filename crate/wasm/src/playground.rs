//! `Playground`: the environment, a controller and the episode's record,
//! bound for JavaScript. Every rule lives in the core; this file only
//! converts arguments and results.

use glam::Vec3;
use serde_json::json;
use sttw_core::control::{Controller, OnnxActor};
use sttw_core::controllers::{build_controller, ControllerError, ControllerOptions, CONTROLLERS};
use sttw_core::env::{run_episode, Env, EnvParams, Episode, Scenario, StepInfo, Termination};
use sttw_core::terrain::edit::{self, Edit};
use sttw_core::terrain::{builtin, generate, Terrain, BUILTIN_NAMES};
use sttw_render::snapshot::{self, CellClass, FallPose, Snapshot};
use wasm_bindgen::prelude::*;

/// Most trail points kept (one per control step).
const TRAIL_MAX: usize = 20_000;
/// `run()` stops after this many steps even if the episode goes on.
const RUN_MAX_STEPS: u32 = 1_000_000;
/// Most runs one `evaluate` call makes (the page asks for 25 a scenario).
const EVAL_MAX_RUNS: u64 = 1000;
/// How near an obstacle a click may land and still pick it, in top-view
/// pixels (the page converts them to metres at the view's scale).
pub const PICK_REACH_PX: f64 = 8.0;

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

/// Whether controller `name` is built from the episode's seed: RRT* draws
/// its samples from it, as `sttw run --seed S` and `sttw eval --suite`
/// seed it ([`ControllerOptions::rrt_seed`]), so a new seed plans again.
fn planned_from_seed(name: &str) -> bool {
    name == "rrt"
}

fn js_err(msg: impl std::fmt::Display) -> JsValue {
    JsValue::from_str(&msg.to_string())
}

/// Builds `name` from the core's registry (a baseline plans on the whole
/// map with Table 2's K_rid, RRT* from the episode's seed `seed`, as
/// `sttw run --seed`), with what the page draws of its plan.
fn make_controller(
    name: &str,
    env: &Env,
    start: &StepInfo,
    actor_onnx: Option<&[u8]>,
    seed: u64,
) -> Result<Picked, String> {
    let options = ControllerOptions { actor_onnx, rrt_seed: seed, ..Default::default() };
    let built = build_controller(name, env, start, &options).map_err(|e| match e {
        ControllerError::NoActor => "no TD3 actor is loaded: the page loads models/td3_actor.onnx when it exists, or drop an .onnx file on the page".to_string(),
        e => e.to_string(),
    })?;
    let plan = built.plan.map(|plan| {
        let terrain = env.terrain();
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
            format!("{}: no path ({e}); following {follows}", plan.planner.as_str())
        });
        PlanNote { k_rid_deg_per_m: built.k_rid_deg_per_m.unwrap_or_default(), error, path }
    });
    Ok(Picked { controller: built.controller, plan })
}

/// One step of the page's plots (the Fig. 8 panels), as the page reads it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TraceSample {
    pub t_s: f64,
    pub steer_rad: f64,
    /// Roll from the vertical (the bike's convention: positive to the right).
    pub roll_rad: f64,
    pub yaw_rad: f64,
    /// The applied steering torque (scenario I's noise included).
    pub torque_nm: f64,
    pub speed_mps: f64,
    /// The step's reward (0 at the start).
    pub reward: f64,
    /// Scenario II's lateral force, N (the disturbance; 0 otherwise).
    pub lateral_force_n: f64,
}

/// A second controller driving the same terrain and seed beside the first,
/// drawn as a translucent ghost.
struct Ghost {
    name: String,
    /// The seed its controller was built from (RRT* plans from it).
    planned_seed: u64,
    env: Env,
    controller: Box<dyn Controller>,
    ep: Episode,
    trail: Vec<Vec3>,
}

impl Ghost {
    fn push_trail(&mut self) {
        if self.trail.len() < TRAIL_MAX {
            let p = self.ep.info.rear_contact_m;
            self.trail.push(Vec3::new(p.x as f32, p.y as f32, self.ep.info.surface_z_m as f32));
        }
    }
}

/// One run of [`Playground::evaluate`]: what `sttw eval` prints per run,
/// and where the run ended (the top view marks failures there).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EvalRun {
    pub seed: u64,
    pub completed: bool,
    pub termination: &'static str,
    pub distance_m: f64,
    pub sim_time_s: f64,
    pub x_m: f64,
    pub y_m: f64,
}

/// Whether an end is one the view shows as a fall (the bike tips over).
fn falls(end: Option<Termination>) -> bool {
    matches!(end, Some(Termination::FellOff | Termination::Capsized | Termination::Collided | Termination::HitStep))
}

/// What the page's readout shows of the episode now ([`Playground::state`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PageState {
    pub t_s: f64,
    pub steps: u64,
    pub distance_m: f64,
    pub max_distance_m: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
    /// How the episode ended (`None` while it runs).
    pub termination: Option<&'static str>,
    pub done: bool,
    pub completed: bool,
    pub lean_rad: f64,
    pub steer_rad: f64,
    pub yaw_rad: f64,
    pub speed_mps: f64,
    pub torque_nm: f64,
    /// Scenario II's lateral force this step, N.
    pub lateral_force_n: f64,
    pub reward: f64,
    pub episode_return: f64,
    pub controller: String,
    /// A baseline's gain, deg/m (`None` for the PID and the actor).
    pub k_rid_deg_per_m: Option<f64>,
    /// Why a baseline's planner found no path.
    pub plan_error: Option<String>,
    pub scenario: &'static str,
    pub seed: u64,
    pub terrain: String,
    pub finish_x_m: f64,
    pub time_limit_s: f64,
    /// The second controller's run, if one drives.
    pub ghost: Option<GhostState>,
}

/// What the readout shows of the ghost.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GhostState {
    pub controller: String,
    pub t_s: f64,
    pub distance_m: f64,
    pub termination: Option<&'static str>,
    pub done: bool,
    pub x_m: f64,
    pub y_m: f64,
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
    /// The seed the controller was built from (RRT* plans from it; a reset
    /// with another seed plans again).
    planned_seed: u64,
    /// The baseline's plan (re-planned whenever the terrain changes).
    plan: Option<PlanNote>,
    actor_onnx: Option<Vec<u8>>,
    /// The episode in progress (sttw-core's stepping loop, as natively).
    ep: Episode,
    trail: Vec<Vec3>,
    /// One sample per step: the plots.
    trace: Vec<TraceSample>,
    /// The second controller, if one is set.
    ghost: Option<Ghost>,
    /// A terrain shown while an item is dragged (validated, not yet
    /// driven): the environment keeps the terrain the drag started on.
    preview: Option<Terrain>,
}

impl Playground {
    fn with_terrain(terrain: Terrain) -> Result<Self, String> {
        let env = Env::new(terrain.clone(), EnvParams::default(), Scenario::None).map_err(|e| e.to_string())?;
        // A new environment is reset: its info is the start's.
        let start = *env.info();
        let Picked { controller, plan } = make_controller("pid", &env, &start, None, 0)?;
        let ep = Episode::start(&mut env.clone(), None, 0);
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
            planned_seed: 0,
            plan,
            actor_onnx: None,
            ep,
            trail: Vec::new(),
            trace: Vec::new(),
            ghost: None,
            preview: None,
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
        self.preview = None;
        self.generation += 1;
        if let Some(name) = self.ghost.as_ref().map(|g| g.name.clone()) {
            // The ghost drives the new terrain too, or goes if it cannot.
            self.ghost = self.make_ghost(&name).ok();
        }
        let name = self.controller_name.clone();
        let picked = match make_controller(&name, &self.env, &self.start, self.actor_onnx.as_deref(), self.seed) {
            Ok(p) => p,
            Err(_) => {
                self.controller_name = "pid".into();
                make_controller("pid", &self.env, &self.start, None, self.seed)?
            }
        };
        self.use_controller(picked);
        self.reset(self.seed);
        Ok(())
    }

    /// Drives with `picked`, built from the current seed.
    fn use_controller(&mut self, picked: Picked) {
        self.controller = picked.controller;
        self.plan = picked.plan;
        self.planned_seed = self.seed;
    }

    pub fn env(&self) -> &Env {
        &self.env
    }

    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    /// The terrain to draw: a drag's preview, else the terrain driven.
    pub fn display_terrain(&self) -> &Terrain {
        self.preview.as_ref().unwrap_or(&self.terrain)
    }

    /// The ghost's scene and trail, if a second controller drives.
    pub fn ghost_scene(&self) -> Option<(Snapshot, &[Vec3])> {
        let g = self.ghost.as_ref()?;
        let unoccluded = &self.unoccluded;
        Some((Snapshot::capture(&g.env, &g.ep.obs.grid, unoccluded), &g.trail[..]))
    }

    /// How far into its fall the bike is drawn `t_s` after the episode
    /// ended in one (fell off, capsized, collided, hit a step); `None` while
    /// it runs or after a finish or the time limit. Off the runway it drops
    /// to the canyon floor.
    pub fn fall_pose(&self, t_s: f64) -> Option<(f32, FallPose)> {
        if !falls(self.ep.end) {
            return None;
        }
        let i = &self.ep.info;
        let drop_m =
            if self.ep.end == Some(Termination::FellOff) { i.surface_z_m - self.terrain.ground_z_m() } else { 0.0 };
        let lean = i.roll_from_vertical_rad as f32;
        Some((lean, FallPose::at(t_s as f32, lean, drop_m as f32)))
    }

    fn make_ghost(&self, name: &str) -> Result<Ghost, String> {
        let mut env = self.env.clone();
        // Built from the start pose, as the first controller is (the
        // environment may be mid-episode).
        let Picked { mut controller, .. } =
            make_controller(name, &env, &self.start, self.actor_onnx.as_deref(), self.seed)?;
        let ep = Episode::start(&mut env, Some(controller.as_mut()), self.seed);
        let mut g = Ghost { name: name.to_string(), planned_seed: self.seed, env, controller, ep, trail: Vec::new() };
        g.push_trail();
        Ok(g)
    }

    /// Runs `runs` episodes (seeds `seed`, `seed + 1`, …) of controller
    /// `name` on this terrain under `scenario`, as `sttw eval` does: one
    /// environment, `run_episode` per seed. Baselines plan as the page
    /// plans them (Table 2's K_rid); RRT* plans again for each run from its
    /// seed, as `sttw run --controller rrt --seed S` does.
    pub fn evaluate_native(
        &self,
        name: &str,
        scenario: Scenario,
        runs: u64,
        seed: u64,
    ) -> Result<Vec<EvalRun>, String> {
        if runs == 0 || runs > EVAL_MAX_RUNS {
            return Err(format!("runs must be 1 to {EVAL_MAX_RUNS}, not {runs}"));
        }
        if seed.checked_add(runs - 1).is_none() {
            return Err(format!("seeds {seed} + {runs} pass u64's largest"));
        }
        let mut env = Env::new(self.terrain.clone(), EnvParams::default(), scenario).map_err(|e| e.to_string())?;
        let start = *env.info();
        let Picked { mut controller, .. } = make_controller(name, &env, &start, self.actor_onnx.as_deref(), seed)?;
        (seed..seed + runs)
            .map(|s| {
                if s != seed && planned_from_seed(name) {
                    controller = make_controller(name, &env, &start, self.actor_onnx.as_deref(), s)?.controller;
                }
                let out = run_episode(&mut env, controller.as_mut(), s, false).map_err(|e| e.to_string())?;
                let end = env.info().rear_contact_m;
                Ok(EvalRun {
                    seed: s,
                    completed: out.completed,
                    termination: out.termination.as_str(),
                    distance_m: out.distance_m,
                    sim_time_s: out.sim_time_s,
                    x_m: end.x,
                    y_m: end.y,
                })
            })
            .collect()
    }

    /// The last step's info (Rust callers: exact values, no JSON).
    pub fn info(&self) -> &StepInfo {
        &self.ep.info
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
        Snapshot::capture(&self.env, &self.ep.obs.grid, &self.unoccluded)
    }

    fn record(&mut self) {
        let (i, b) = (&self.ep.info, &self.ep.info.bike);
        self.trace.push(TraceSample {
            t_s: i.t_s,
            steer_rad: b.steer_rad,
            roll_rad: i.roll_from_vertical_rad,
            yaw_rad: b.yaw_rad,
            torque_nm: i.applied_steer_torque_nm,
            speed_mps: b.speed_mps,
            reward: self.ep.last_reward,
            lateral_force_n: i.lateral_force_n,
        });
        self.push_trail();
    }

    fn push_trail(&mut self) {
        if self.trail.len() < TRAIL_MAX {
            let p = self.ep.info.rear_contact_m;
            self.trail.push(Vec3::new(p.x as f32, p.y as f32, self.ep.info.surface_z_m as f32));
        }
    }

    fn done(&self) -> bool {
        self.ep.is_over()
    }

    /// The readout's state (typed; [`Playground::state`] is its JSON).
    pub fn page_state(&self) -> PageState {
        let i = &self.ep.info;
        let b = &i.bike;
        PageState {
            t_s: i.t_s,
            steps: i.steps,
            distance_m: i.distance_m,
            max_distance_m: i.max_distance_m,
            x_m: i.rear_contact_m.x,
            y_m: i.rear_contact_m.y,
            heading_rad: i.heading_rad,
            termination: self.ep.end.map(|t| t.as_str()),
            done: self.done(),
            completed: self.ep.end == Some(sttw_core::env::Termination::Finished),
            lean_rad: i.roll_from_vertical_rad,
            steer_rad: b.steer_rad,
            yaw_rad: b.yaw_rad,
            speed_mps: b.speed_mps,
            torque_nm: i.applied_steer_torque_nm,
            lateral_force_n: i.lateral_force_n,
            reward: self.ep.last_reward,
            episode_return: self.ep.episode_return,
            controller: self.controller_name.clone(),
            k_rid_deg_per_m: self.plan.as_ref().map(|p| p.k_rid_deg_per_m),
            plan_error: self.plan.as_ref().and_then(|p| p.error.clone()),
            scenario: self.scenario.as_str(),
            seed: self.seed,
            terrain: self.terrain.name().to_string(),
            finish_x_m: self.terrain.finish_x_m(),
            time_limit_s: self.env.time_limit_s(),
            ghost: self.ghost.as_ref().map(|g| GhostState {
                controller: g.name.clone(),
                t_s: g.ep.info.t_s,
                distance_m: g.ep.info.distance_m,
                termination: g.ep.end.map(|t| t.as_str()),
                done: g.ep.is_over(),
                x_m: g.ep.info.rear_contact_m.x,
                y_m: g.ep.info.rear_contact_m.y,
            }),
        }
    }

    /// [`Playground::step`] for Rust callers (errors as the core's). A
    /// ghost steps alongside and goes on after the first run ends; a step
    /// counts when either moved.
    pub fn step_native(&mut self, n: u32) -> Result<u32, sttw_core::env::EnvError> {
        let mut taken = 0;
        while taken < n {
            let main = self.ep.step(&mut self.env, self.controller.as_mut())?;
            if main {
                self.record();
            }
            let ghost = match self.ghost.as_mut() {
                Some(g) => {
                    let moved = g.ep.step(&mut g.env, g.controller.as_mut())?;
                    if moved {
                        g.push_trail();
                    }
                    moved
                }
                None => false,
            };
            if !(main || ghost) {
                break;
            }
            taken += 1;
        }
        Ok(taken)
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

    /// The editable fields' names, labels and units (JSON array).
    pub fn edit_fields() -> String {
        serde_json::to_string(&edit::EDIT_FIELDS).unwrap_or_default()
    }

    /// The controllers that can be picked: the core's registry (JSON array
    /// of {name, label, needs_actor, plans}).
    pub fn controllers() -> String {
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

    /// Applies `edit_json` to the terrain being driven and shows the result
    /// without driving it (a drag in progress); on error the last good
    /// preview stays and the message says which rule refused it.
    pub fn preview_edit(&mut self, edit_json: &str) -> Result<(), JsValue> {
        let e: Edit = serde_json::from_str(edit_json).map_err(|e| js_err(format!("bad edit: {e}")))?;
        let t = edit::apply(&self.terrain, &e).map_err(js_err)?;
        self.preview = Some(t);
        self.generation += 1;
        Ok(())
    }

    /// The terrain drawn now as JSON: a drag's preview while one is shown.
    pub fn display_terrain_json(&self) -> String {
        self.display_terrain().to_json()
    }

    /// Drops a drag's preview (the drag was refused or cancelled).
    pub fn end_preview(&mut self) {
        if self.preview.take().is_some() {
            self.generation += 1;
        }
    }

    /// Where pieces meet with a step a wheel cannot roll over (the
    /// environment's `max_step_m`): JSON array of `{message, step_m, x_m,
    /// y_m, low_piece, high_piece}`; empty when there is none.
    pub fn height_steps(&self) -> String {
        let steps: Vec<_> = self
            .terrain
            .height_steps(self.env.params().max_step_m)
            .into_iter()
            .map(|s| json!({"message": s.message(), "step_m": s.step_m, "x_m": s.x_m, "y_m": s.y_m, "low_piece": s.low_piece, "high_piece": s.high_piece}))
            .collect();
        serde_json::Value::Array(steps).to_string()
    }

    /// A second controller (`pid`, `td3`, `apf`, …) drives the same terrain
    /// and seed as a ghost; `""` or `none` removes it.
    pub fn set_ghost(&mut self, name: &str) -> Result<(), JsValue> {
        if name.is_empty() || name == "none" {
            self.ghost = None;
            return Ok(());
        }
        self.ghost = Some(self.make_ghost(name).map_err(js_err)?);
        self.reset(self.seed);
        Ok(())
    }

    /// `evaluate_native` for the page's worker: JSON array of runs.
    pub fn evaluate(&self, name: &str, scenario: &str, runs: u64, seed: u64) -> Result<String, JsValue> {
        let scenario = scenario.parse::<Scenario>().map_err(js_err)?;
        let runs = self.evaluate_native(name, scenario, runs, seed).map_err(js_err)?;
        serde_json::to_string(&runs).map_err(js_err)
    }

    /// The item under map point (x, y): `{"kind", "index"}` JSON or `null`.
    /// An obstacle within `reach_m` of the point is picked before the
    /// piece under it (small obstacles are easy to hit).
    pub fn pick(&self, x_m: f64, y_m: f64, reach_m: f64) -> String {
        match edit::pick_near(&self.terrain, x_m, y_m, reach_m) {
            Some((kind, index)) => json!({"kind": kind, "index": index}).to_string(),
            None => "null".into(),
        }
    }

    /// Picks the controller by name (`pid`, `td3`, `apf`, `ryou`, `rrt`).
    /// A planner that finds no path is no error: it drives its partial path
    /// and `state().plan_error` says why.
    pub fn set_controller(&mut self, name: &str) -> Result<(), JsValue> {
        let picked =
            make_controller(name, &self.env, &self.start, self.actor_onnx.as_deref(), self.seed).map_err(js_err)?;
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
        self.scenario = name.parse::<Scenario>().map_err(js_err)?;
        let t = self.terrain.clone();
        self.install(t).map_err(js_err)
    }

    /// Starts a new episode; the seed drives the scenario's noise and
    /// RRT*'s samples (a new seed plans it again, as `sttw run --seed`).
    pub fn reset(&mut self, seed: u64) {
        self.seed = seed;
        if planned_from_seed(&self.controller_name) && self.planned_seed != seed {
            match make_controller(&self.controller_name, &self.env, &self.start, self.actor_onnx.as_deref(), seed) {
                Ok(picked) => self.use_controller(picked),
                // A planner always builds (no path is a plan note); should
                // that change, the readout says why the old plan drives.
                Err(e) => {
                    if let Some(p) = self.plan.as_mut() {
                        p.error = Some(format!("not planned again for seed {seed}: {e}"));
                    }
                }
            }
        }
        self.ep = Episode::start(&mut self.env, Some(self.controller.as_mut()), seed);
        self.trail.clear();
        self.trace.clear();
        self.record();
        if let Some(g) = self.ghost.as_mut() {
            if planned_from_seed(&g.name) && g.planned_seed != seed {
                if let Ok(p) = make_controller(&g.name, &g.env, &self.start, self.actor_onnx.as_deref(), seed) {
                    g.controller = p.controller;
                    g.planned_seed = seed;
                }
            }
            g.ep = Episode::start(&mut g.env, Some(g.controller.as_mut()), seed);
            g.trail.clear();
            g.push_trail();
        }
    }

    /// Pixels of reach a click has for picking obstacles ([`PICK_REACH_PX`]).
    pub fn pick_reach_px() -> f64 {
        PICK_REACH_PX
    }

    /// Advances up to `n` control steps (stops at the episode's end);
    /// returns the steps taken. An environment error is thrown (the page
    /// shows it), never dropped; a non-finite torque ends the episode as
    /// `bad_action`, as natively.
    pub fn step(&mut self, n: u32) -> Result<u32, JsValue> {
        self.step_native(n).map_err(js_err)
    }

    /// Turbo: runs to the episode's end without drawing; returns the steps taken.
    pub fn run(&mut self) -> Result<u32, JsValue> {
        self.step(RUN_MAX_STEPS)
    }

    /// The episode's state (JSON): time, distance, termination, angles
    /// (the bike's convention: positive lean and steer to the right), the
    /// torque, reward and return; for a baseline its K_rid and, when its
    /// planner found no path, why (`plan_error`).
    pub fn state(&self) -> String {
        serde_json::to_string(&self.page_state()).unwrap_or_default()
    }

    /// The 41 × 41 grid the agent sees now (row-major, ±1).
    pub fn grid(&self) -> Vec<f32> {
        self.ep.obs.grid.to_vec()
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

    /// The episode's trace from step `from` on: a JSON array of
    /// [`TraceSample`]s (named fields; the page never counts columns).
    pub fn trace_since(&self, from: usize) -> String {
        serde_json::to_string(self.trace.get(from..).unwrap_or(&[])).unwrap_or_default()
    }

    /// Control period, s (25 Hz, §4.3).
    pub fn control_dt_s(&self) -> f64 {
        self.env.params().control_dt_s()
    }

    /// Mean time of one actor inference on the current observation, µs
    /// (`n` runs, timed with the JS clock); errors when no actor is loaded.
    pub fn actor_infer_us(&mut self, n: u32) -> Result<f64, JsValue> {
        let bytes = self.actor_onnx.as_deref().ok_or_else(|| js_err("no TD3 actor is loaded"))?;
        let mut actor = OnnxActor::from_bytes(bytes).map_err(js_err)?;
        let n = n.max(1);
        let t0 = js_sys::Date::now();
        for _ in 0..n {
            actor.torque_nm(&self.ep.obs.grid, &self.ep.obs.s_b).map_err(js_err)?;
        }
        Ok((js_sys::Date::now() - t0) * 1000.0 / n as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sttw_core::control::{LaneKeeper, LeanPid, LeanPidParams};

    #[test]
    fn evaluate_gives_what_run_episode_gives_seed_by_seed() {
        let pg = Playground::new().unwrap_or_else(|_| panic!("playground"));
        let runs = pg.evaluate_native("pid", Scenario::Force, 3, 5).unwrap();
        let mut env = Env::new(builtin("training").unwrap(), EnvParams::default(), Scenario::Force).unwrap();
        let mut pid = LaneKeeper::from_start(env.info(), LeanPid::new(LeanPidParams::default()));
        for (k, r) in runs.iter().enumerate() {
            let out = run_episode(&mut env, &mut pid, 5 + k as u64, false).unwrap();
            assert_eq!((r.seed, r.termination, r.distance_m), (5 + k as u64, out.termination.as_str(), out.distance_m));
        }
        assert!(pg.evaluate_native("pid", Scenario::None, 0, 0).is_err());
        assert!(pg.evaluate_native("pid", Scenario::None, 2, u64::MAX).is_err(), "seeds would wrap");
        assert!(pg.evaluate_native("nope", Scenario::None, 1, 0).is_err());
    }

    #[test]
    fn rrt_plans_from_the_episode_seed_as_sttw_run_does() {
        let terrain = builtin("test4").unwrap();
        // What `sttw run --terrain test4 --controller rrt --seed S` drives.
        let cli = |seed: u64| {
            let mut env = Env::new(terrain.clone(), EnvParams::default(), Scenario::None).unwrap();
            let start = *env.info();
            let mut built =
                build_controller("rrt", &env, &start, &ControllerOptions { rrt_seed: seed, ..Default::default() })
                    .unwrap();
            run_episode(&mut env, built.controller.as_mut(), seed, false).unwrap().distance_m
        };
        let want = [cli(7), cli(8)];
        assert_ne!(want[0], want[1], "on test 4 the seed moves RRT*'s path, so this test can tell");
        let mut pg = Playground::with_terrain(terrain.clone()).unwrap();
        let runs = pg.evaluate_native("rrt", Scenario::None, 2, 7).unwrap();
        assert_eq!(runs.iter().map(|r| r.distance_m).collect::<Vec<_>>(), want, "the evaluation");
        // The page's own runs: RRT* picked, then reset with each seed.
        assert!(pg.set_controller("rrt").is_ok());
        for (seed, want) in [(8, want[1]), (7, want[0])] {
            pg.reset(seed);
            pg.step_native(100_000).unwrap();
            assert_eq!(pg.info().distance_m, want, "the page's run, seed {seed}");
        }
        // The ghost plans from the seed too.
        pg.set_controller("pid").ok();
        pg.ghost = Some(pg.make_ghost("rrt").unwrap());
        pg.reset(8);
        pg.step_native(100_000).unwrap();
        assert_eq!(pg.page_state().ghost.unwrap().distance_m, want[1], "the ghost, seed 8");
    }

    #[test]
    fn a_ghost_drives_as_it_would_alone_and_runs_on_after_the_first_ends() {
        let mut alone = Playground::new().unwrap_or_else(|_| panic!("playground"));
        alone.step_native(10_000).unwrap();
        let pid_end = alone.info().distance_m;
        let mut pg = Playground::new().unwrap_or_else(|_| panic!("playground"));
        pg.ghost = Some(pg.make_ghost("pid").unwrap());
        pg.reset(0);
        // The first run ends at once: the ghost still drives to its end.
        pg.ep.end = Some(Termination::Collided);
        pg.step_native(10_000).unwrap();
        let g = pg.page_state().ghost.unwrap();
        assert_eq!((g.distance_m, g.termination), (pid_end, Some("fell_off")));
        let g_steps = pg.ghost.as_ref().unwrap().ep.info.steps;
        assert!(pg.ghost_scene().is_some_and(|(_, trail)| trail.len() as u64 == g_steps + 1));
    }

    #[test]
    fn a_fall_is_drawn_only_after_a_failing_end() {
        let mut pg = Playground::new().unwrap_or_else(|_| panic!("playground"));
        assert!(pg.fall_pose(1.0).is_none(), "running");
        pg.step_native(10_000).unwrap();
        assert_eq!(pg.page_state().termination, Some("fell_off"));
        let (_, f) = pg.fall_pose(2.0).unwrap();
        assert!(f.lean_rad.abs() > 1.4 && f.drop_m > 2.5, "{f:?}");
    }
}
