//! [`PageSession`]: what the playground page holds between frames — the
//! terrain (and a dragged edit's preview of it), the controller driving and
//! a baseline's plan, the episode in progress with its trail and trace, a
//! ghost beside it, and the marks the views draw. The wasm binding
//! (`crate/wasm`) turns JavaScript values into these calls and their results
//! back; the rules are here and in the core. Plain Rust, tested natively.

use crate::snapshot::{self, FallPose, Frame, Snapshot};
use glam::Vec3;
use serde::Serialize;
use sttw_core::control::{Controller, OnnxActor};
use sttw_core::controllers::{build_controller, controller_info, ControllerError, ControllerOptions};
use sttw_core::env::{Env, EnvError, EnvParams, Episode, Scenario, StepInfo, Termination};
use sttw_core::eval::{build_draws_from_seed, evaluate_runway, Driver, EvalError, Evaluation, NoObserver, Run, Seeds};
use sttw_core::terrain::edit::{self, Edit, ItemKind};
use sttw_core::terrain::{builtin, FeatureKind, Terrain};

/// Most trail points kept (one per control step).
pub const TRAIL_MAX: usize = 20_000;
/// [`PageSession::run`] stops after this many steps even if the episode goes on.
pub const RUN_MAX_STEPS: u32 = 1_000_000;
/// Most runs one [`PageSession::evaluate`] makes (the page asks for 25 a scenario).
pub const EVAL_MAX_RUNS: u64 = 1000;
/// How near an obstacle a click may land and still pick it, in top-view
/// pixels (the page converts them to metres at the view's scale).
pub const PICK_REACH_PX: f64 = 8.0;
/// Most steps an episode's replay record holds (an episode of 800 s at
/// 25 Hz; past it the replay stops at its last recorded step).
pub const REPLAY_MAX_FRAMES: usize = 20_000;
/// What the replay record may take at most, the ghost's included: its two
/// records of at most [`REPLAY_MAX_FRAMES`] [`Frame`]s each (a test holds
/// the frame's size to it).
pub const REPLAY_MAX_BYTES: usize = 32 << 20;
/// Most failure and step marks drawn (an evaluation of 4 controllers × 4
/// scenarios × 25 runs fails at most 400 times).
pub const MAX_MARKS: usize = 2000;

/// A scenario as the page names it: the core's [`Scenario`] with the
/// paper's numeral (§5.2) and what a person reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ScenarioLabel {
    /// The core's name ([`Scenario::as_str`]).
    pub name: &'static str,
    /// The paper's numeral (`none` for no disturbance): the evaluation table's head.
    pub short: &'static str,
    /// The scenario menu's entry.
    pub label: &'static str,
    /// What the disturbance is (the table head's tooltip).
    pub title: &'static str,
}

/// Every scenario of [`Scenario::ALL`], in its order, labelled.
pub const SCENARIOS: [ScenarioLabel; 4] = [
    ScenarioLabel { name: "none", short: "none", label: "none", title: "no noise" },
    ScenarioLabel { name: "actuator", short: "I", label: "I: actuator noise", title: "I: actuator noise" },
    ScenarioLabel { name: "force", short: "II", label: "II: lateral force", title: "II: lateral force" },
    ScenarioLabel {
        name: "perception",
        short: "III",
        label: "III: perception errors",
        title: "III: perception errors",
    },
];

/// Whether an end is one the views draw as a fall (the bike tips over; off
/// the runway it drops to the floor): every real failure of the bike, not a
/// finish, the time limit or a controller's bad torque.
pub fn ends_in_fall(end: Termination) -> bool {
    matches!(end, Termination::FellOff | Termination::Capsized | Termination::Collided | Termination::HitStep)
}

/// What the page says when a controller needs an actor and none is loaded.
const NO_ACTOR: &str =
    "no TD3 actor is loaded: the page loads models/td3_actor.onnx when it exists, or drop an .onnx file on the page";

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
        ControllerError::NoActor => NO_ACTOR.to_string(),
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

/// Where `info` puts the rear contact, on the surface: one trail point.
fn trail_point(info: &StepInfo) -> Vec3 {
    let p = info.rear_contact_m;
    Vec3::new(p.x as f32, p.y as f32, info.surface_z_m as f32)
}

/// Point (x, y) on `terrain`'s surface there, or on the canyon floor off it.
fn on_surface(terrain: &Terrain, x_m: f64, y_m: f64) -> Vec3 {
    let z_m = terrain.surface_at(x_m, y_m).map_or(terrain.ground_z_m(), |s| s.z_m);
    Vec3::new(x_m as f32, y_m as f32, z_m as f32)
}

/// Serialises a count or seed as a plain number (JavaScript's, rounded past
/// 2^53 as `JSON.parse` would round it) rather than refusing it there.
fn as_number<S: serde::Serializer>(v: &u64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(*v as f64)
}

/// One step of the page's plots (the Fig. 8 panels), as the page reads it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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

impl TraceSample {
    fn of(ep: &Episode) -> Self {
        let (i, b) = (&ep.info, &ep.info.bike);
        Self {
            t_s: i.t_s,
            steer_rad: b.steer_rad,
            roll_rad: i.roll_from_vertical_rad,
            yaw_rad: b.yaw_rad,
            torque_nm: i.applied_steer_torque_nm,
            speed_mps: b.speed_mps,
            reward: ep.last_reward,
            lateral_force_n: i.lateral_force_n,
        }
    }
}

/// A second controller driving the same terrain and seed beside the first,
/// drawn as a translucent ghost.
struct Ghost {
    name: String,
    /// One frame a step, for replays (at most [`REPLAY_MAX_FRAMES`]).
    frames: Vec<Frame>,
    /// The seed its controller was built from (RRT* plans from it).
    planned_seed: u64,
    env: Env,
    controller: Box<dyn Controller>,
    ep: Episode,
    trail: Vec<Vec3>,
}

impl Ghost {
    fn push_trail(&mut self, max_frames: usize) {
        if self.trail.len() < TRAIL_MAX {
            self.trail.push(trail_point(&self.ep.info));
        }
        push_frame(&mut self.frames, Frame::of(&self.env, &self.ep.obs.grid), max_frames);
    }
}

/// Appends `frame` to a replay record holding at most `max` frames (past
/// it, drops it). The record grows by doubling but never beyond `max`, so
/// its memory is at most `max` frames.
fn push_frame(frames: &mut Vec<Frame>, frame: Frame, max: usize) {
    let len = frames.len();
    if len >= max {
        return;
    }
    if len == frames.capacity() {
        frames.reserve_exact(len.max(1).min(max - len));
    }
    frames.push(frame);
}

/// Whether runs of `controller` under `scenario` differ from seed to seed:
/// the scenario's noise is drawn from the seed and reaches the controller
/// (the core's [`Scenario::noise_reaches`]: scenario III's only one that
/// reads the grid), or its build draws from the seed (RRT*, the core's
/// [`build_draws_from_seed`]). Without either every seed drives the same
/// episode, and the page runs it once. An unknown name counts as reading
/// the grid (its evaluation fails anyway).
pub fn seed_matters(controller: &str, scenario: Scenario) -> bool {
    let senses_grid = controller_info(controller).map_or(true, |c| c.senses_grid);
    build_draws_from_seed(controller) || scenario.noise_reaches(senses_grid)
}

/// One cell of the page's evaluation table: a controller's runs under one
/// scenario ([`PageSession::evaluate`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalCell {
    /// Every seed drives the same episode ([`seed_matters`] is false): the
    /// one run in `runs` stands for them all.
    pub deterministic: bool,
    pub runs: Vec<EvalRun>,
}

/// One run of [`PageSession::evaluate`] as the page reads it: the core's
/// [`Run`] (what `sttw eval` prints per run), with where it ended (the
/// front wheel's contact: the top view marks failures there).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalRun {
    #[serde(serialize_with = "as_number")]
    pub seed: u64,
    pub completed: bool,
    pub termination: &'static str,
    /// The paper's `d`: the rear contact's x at the end, m.
    pub distance_m: f64,
    pub sim_time_s: f64,
    /// The front contact at the end, map frame, m.
    pub x_m: f64,
    pub y_m: f64,
    /// The feature a failed run is put down to (the core's `feature_at`).
    pub feature: Option<FeatureKind>,
}

impl EvalRun {
    pub fn of(run: &Run) -> Self {
        Self {
            seed: run.seed,
            completed: run.completed,
            termination: run.termination.as_str(),
            distance_m: run.distance_m,
            sim_time_s: run.sim_time_s,
            x_m: run.end_x_m,
            y_m: run.end_y_m,
            feature: run.feature,
        }
    }
}

/// What the page's readout shows of the episode now ([`PageSession::readout`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Readout {
    pub t_s: f64,
    #[serde(serialize_with = "as_number")]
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
    /// The end is one the views draw as a fall ([`ends_in_fall`]).
    pub ended_in_fall: bool,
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
    #[serde(serialize_with = "as_number")]
    pub seed: u64,
    pub terrain: String,
    pub finish_x_m: f64,
    pub time_limit_s: f64,
    /// The second controller's run, if one drives.
    pub ghost: Option<GhostReadout>,
}

/// A recorded instant of the episode, shown while the page replays it
/// ([`PageSession::set_replay`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayReadout {
    /// The step shown (0: the start).
    #[serde(serialize_with = "as_number")]
    pub step: u64,
    /// Steps recorded (the last is `recorded - 1`).
    #[serde(serialize_with = "as_number")]
    pub recorded: u64,
    pub t_s: f64,
    pub distance_m: f64,
    /// The rear contact, map frame, m.
    pub x_m: f64,
    pub y_m: f64,
    /// The front contact, map frame, m (where an evaluation marks an end).
    pub front_x_m: f64,
    pub front_y_m: f64,
    pub lean_rad: f64,
    pub speed_mps: f64,
    /// How the episode ended, when the step shown is its end.
    pub termination: Option<&'static str>,
}

/// What the readout shows of the ghost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GhostReadout {
    pub controller: String,
    pub t_s: f64,
    pub distance_m: f64,
    pub termination: Option<&'static str>,
    pub done: bool,
    pub x_m: f64,
    pub y_m: f64,
}

/// An item of the terrain: what a click picks and what an edit added.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Item {
    pub kind: ItemKind,
    pub index: usize,
}

/// The page's session: one terrain, the controller on it, the episode in
/// progress and what the views draw of it.
pub struct PageSession {
    terrain: Terrain,
    /// `terrain` with every occluder see-through: the sensor grid's cells
    /// hidden behind one are told from those truly blocked.
    unoccluded: Terrain,
    /// Bumped whenever the terrain drawn changes (the renderer rebuilds its mesh).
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
    /// One frame per step (at most `replay_max_frames`): what a replay draws.
    frames: Vec<Frame>,
    /// [`REPLAY_MAX_FRAMES`] (lowered by tests to reach it).
    replay_max_frames: usize,
    /// The recorded step the views show instead of the present one.
    replay_at: Option<usize>,
    /// The second controller, if one is set.
    ghost: Option<Ghost>,
    /// A terrain shown while an item is dragged (validated, not yet
    /// driven): the environment keeps the terrain the drag started on.
    preview: Option<Terrain>,
    /// Where pieces of the terrain drawn meet with a step a wheel cannot
    /// roll over (found again whenever it changes).
    step_marks: Vec<Vec3>,
    /// Where the last evaluation's runs failed, on the surface.
    fail_marks: Vec<Vec3>,
}

impl PageSession {
    /// The session on the training terrain with the PID controller.
    pub fn new() -> Result<Self, String> {
        Self::with_terrain(builtin("training").map_err(|e| e.to_string())?)
    }

    /// The session on `terrain` with the PID controller, seed 0.
    pub fn with_terrain(terrain: Terrain) -> Result<Self, String> {
        let env = Env::new(terrain.clone(), EnvParams::default(), Scenario::None).map_err(|e| e.to_string())?;
        // A new environment is reset: its info is the start's.
        let start = *env.info();
        let Picked { controller, plan } = make_controller("pid", &env, &start, None, 0)?;
        let ep = Episode::start(&mut env.clone(), None, 0);
        let mut s = Self {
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
            frames: Vec::new(),
            replay_max_frames: REPLAY_MAX_FRAMES,
            replay_at: None,
            ghost: None,
            preview: None,
            step_marks: Vec::new(),
            fail_marks: Vec::new(),
        };
        s.find_step_marks();
        s.reset(0);
        Ok(s)
    }

    /// Swaps in a validated terrain: a new environment, the same controller
    /// choice (a planner plans again on the new map; one that cannot be
    /// built there gives way to the PID), a fresh episode with the current
    /// seed, the ghost on the new terrain too (or none if it cannot drive it).
    pub fn install(&mut self, terrain: Terrain) -> Result<(), String> {
        let env = Env::new(terrain.clone(), EnvParams::default(), self.scenario).map_err(|e| e.to_string())?;
        self.start = *env.info();
        self.env = env;
        self.unoccluded = snapshot::unoccluded(&terrain);
        self.terrain = terrain;
        self.preview = None;
        // An evaluation's failures were on the terrain it ran on.
        self.fail_marks.clear();
        self.terrain_drawn_changed();
        if let Some(name) = self.ghost.as_ref().map(|g| g.name.clone()) {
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

    /// Applies `edit` to the terrain driven and drives the result; on error
    /// nothing changes and the message says which rule refused it. Returns
    /// the item the edit added, if it added one.
    pub fn edit(&mut self, edit: &Edit) -> Result<Option<Item>, String> {
        let t = edit::apply(&self.terrain, edit).map_err(|e| e.to_string())?;
        let added = match edit {
            Edit::AddRoad | Edit::AddPlatform { .. } => {
                Some(Item { kind: ItemKind::Piece, index: t.spec().pieces.len().saturating_sub(1) })
            }
            Edit::AddObstacle { .. } => {
                Some(Item { kind: ItemKind::Obstacle, index: t.spec().obstacles.len().saturating_sub(1) })
            }
            _ => None,
        };
        self.install(t)?;
        Ok(added)
    }

    /// Shows `edit` applied to the terrain driven without driving it (a drag
    /// in progress); on error the last good preview stays and the message
    /// says which rule refused it.
    pub fn preview_edit(&mut self, edit: &Edit) -> Result<(), String> {
        let t = edit::apply(&self.terrain, edit).map_err(|e| e.to_string())?;
        self.preview = Some(t);
        self.terrain_drawn_changed();
        Ok(())
    }

    /// Drops a drag's preview (the drag was refused or cancelled).
    pub fn end_preview(&mut self) {
        if self.preview.take().is_some() {
            self.terrain_drawn_changed();
        }
    }

    fn terrain_drawn_changed(&mut self) {
        self.generation += 1;
        self.find_step_marks();
    }

    fn find_step_marks(&mut self) {
        let t = self.display_terrain();
        let marks = t
            .height_steps(self.env.params().max_step_m)
            .iter()
            .take(MAX_MARKS)
            .map(|s| on_surface(t, s.x_m, s.y_m))
            .collect();
        self.step_marks = marks;
    }

    /// The item under map point (x, y): an obstacle within `reach_m` of the
    /// point is picked before the piece under it (small obstacles are easy
    /// to hit).
    pub fn pick(&self, x_m: f64, y_m: f64, reach_m: f64) -> Option<Item> {
        edit::pick_near(&self.terrain, x_m, y_m, reach_m).map(|(kind, index)| Item { kind, index })
    }

    /// Drives with `picked`, built from the current seed.
    fn use_controller(&mut self, picked: Picked) {
        self.controller = picked.controller;
        self.plan = picked.plan;
        self.planned_seed = self.seed;
    }

    /// Picks the controller by name (`pid`, `td3`, `apf`, `ryou`, `rrt`)
    /// and starts the episode again. A planner that finds no path is no
    /// error: it drives its partial path and the readout's `plan_error`
    /// says why.
    pub fn set_controller(&mut self, name: &str) -> Result<(), String> {
        let picked = make_controller(name, &self.env, &self.start, self.actor_onnx.as_deref(), self.seed)?;
        self.use_controller(picked);
        self.controller_name = name.to_string();
        // The marks were where the last evaluation's runs failed: not this controller's.
        self.fail_marks.clear();
        self.reset(self.seed);
        Ok(())
    }

    /// Loads an ONNX actor (checked: inputs grid [1,1,41,41] and state
    /// [1,10], output [1,1]) and drives with it.
    pub fn load_actor(&mut self, onnx: &[u8]) -> Result<(), String> {
        let actor = OnnxActor::from_bytes(onnx).map_err(|e| e.to_string())?;
        self.actor_onnx = Some(onnx.to_vec());
        self.use_controller(Picked { controller: Box::new(actor), plan: None });
        self.controller_name = "td3".into();
        self.fail_marks.clear();
        self.reset(self.seed);
        Ok(())
    }

    /// The loaded actor's ONNX bytes.
    pub fn actor_onnx(&self) -> Option<&[u8]> {
        self.actor_onnx.as_deref()
    }

    /// Runs the episode under `scenario` from now on (a new environment, a
    /// fresh episode).
    pub fn set_scenario(&mut self, scenario: Scenario) -> Result<(), String> {
        self.scenario = scenario;
        // The same terrain: its failure marks stay.
        let marks = std::mem::take(&mut self.fail_marks);
        let out = self.install(self.terrain.clone());
        self.fail_marks = marks;
        out
    }

    fn make_ghost(&self, name: &str) -> Result<Ghost, String> {
        let mut env = self.env.clone();
        // Built from the start pose, as the first controller is (the
        // environment may be mid-episode).
        let Picked { mut controller, .. } =
            make_controller(name, &env, &self.start, self.actor_onnx.as_deref(), self.seed)?;
        let ep = Episode::start(&mut env, Some(controller.as_mut()), self.seed);
        let mut g = Ghost {
            name: name.to_string(),
            frames: Vec::new(),
            planned_seed: self.seed,
            env,
            controller,
            ep,
            trail: Vec::new(),
        };
        g.push_trail(self.replay_max_frames);
        Ok(g)
    }

    /// A second controller (`pid`, `td3`, `apf`, …) drives the same terrain
    /// and seed as a ghost (the episode starts again); `None` removes it.
    pub fn set_ghost(&mut self, name: Option<&str>) -> Result<(), String> {
        match name {
            None => self.ghost = None,
            Some(name) => {
                self.ghost = Some(self.make_ghost(name)?);
                self.reset(self.seed);
            }
        }
        Ok(())
    }

    /// Starts a new episode; the seed drives the scenario's noise and
    /// RRT*'s samples (a new seed plans it again, as `sttw run --seed`).
    pub fn reset(&mut self, seed: u64) {
        self.seed = seed;
        if build_draws_from_seed(&self.controller_name) && self.planned_seed != seed {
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
        self.frames.clear();
        self.replay_at = None;
        self.record();
        if let Some(g) = self.ghost.as_mut() {
            if build_draws_from_seed(&g.name) && g.planned_seed != seed {
                if let Ok(p) = make_controller(&g.name, &g.env, &self.start, self.actor_onnx.as_deref(), seed) {
                    g.controller = p.controller;
                    g.planned_seed = seed;
                }
            }
            g.ep = Episode::start(&mut g.env, Some(g.controller.as_mut()), seed);
            g.trail.clear();
            g.frames.clear();
            g.push_trail(self.replay_max_frames);
        }
    }

    fn record(&mut self) {
        self.trace.push(TraceSample::of(&self.ep));
        if self.trail.len() < TRAIL_MAX {
            self.trail.push(trail_point(&self.ep.info));
        }
        push_frame(&mut self.frames, Frame::of(&self.env, &self.ep.obs.grid), self.replay_max_frames);
    }

    /// Advances up to `n` control steps (stops at the episode's end);
    /// returns the steps taken. A ghost steps alongside and goes on after
    /// the first run ends; a step counts when either moved. A non-finite
    /// torque ends the episode as `bad_action`, as natively.
    pub fn step(&mut self, n: u32) -> Result<u32, EnvError> {
        // Stepping goes on from the present: a replay ends.
        self.replay_at = None;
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
                        g.push_trail(self.replay_max_frames);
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

    /// A hand pushing the bike: `force_n` (N, positive to its right) is
    /// added to the lateral force of every step from now on, as scenario
    /// II's force enters the step (so the arrow, the readout and the plot
    /// show it), until set to 0 or the episode is reset.
    pub fn set_push_force_n(&mut self, force_n: f64) {
        self.env.set_external_lateral_force_n(force_n);
    }

    /// The hand's push now, N.
    pub fn push_force_n(&self) -> f64 {
        self.env.external_lateral_force_n()
    }

    /// Turbo: runs to the episode's end (at most [`RUN_MAX_STEPS`]);
    /// returns the steps taken.
    pub fn run(&mut self) -> Result<u32, EnvError> {
        self.step(RUN_MAX_STEPS)
    }

    /// Runs `runs` episodes (seeds `seed`, `seed + 1`, …) of controller
    /// `name` on this terrain under `scenario`: the core's evaluation
    /// ([`sttw_core::eval::evaluate_runway`]), as `sttw eval` runs it
    /// (baselines at Table 2's K_rid, RRT* planned again from each seed).
    /// When no seed changes the run ([`seed_matters`]) it runs once, with
    /// the first seed, and says so.
    pub fn evaluate(&self, name: &str, scenario: Scenario, runs: u64, seed: u64) -> Result<EvalCell, String> {
        if runs > EVAL_MAX_RUNS {
            return Err(format!("runs must be 1 to {EVAL_MAX_RUNS}, not {runs}"));
        }
        // The seeds asked for are checked even when one run stands for them.
        Seeds::new(seed, runs).map_err(|e| e.to_string())?;
        let deterministic = !seed_matters(name, scenario);
        let seeds = Seeds::new(seed, if deterministic { 1 } else { runs }).map_err(|e| e.to_string())?;
        let job =
            Evaluation { driver: Driver { controller: name, actor_onnx: self.actor_onnx.as_deref() }, scenario, seeds };
        let runs = evaluate_runway(&self.terrain, 0, &job, &mut NoObserver).map_err(|e| match e {
            EvalError::Controller { error: ControllerError::NoActor, .. } => NO_ACTOR.to_string(),
            e => e.to_string(),
        })?;
        Ok(EvalCell { deterministic, runs: runs.iter().map(EvalRun::of).collect() })
    }

    /// Marks where runs failed: `xy` holds x, y pairs (map frame, m); each
    /// is drawn on the surface there (the floor off the runway). Pairs that
    /// are not finite are skipped; at most [`MAX_MARKS`] are kept. They go
    /// when the terrain or the controller changes (they were that
    /// evaluation's), not with the scenario.
    pub fn set_fail_marks(&mut self, xy: &[f32]) {
        let t = &self.terrain;
        self.fail_marks = xy
            .chunks_exact(2)
            .filter(|p| p[0].is_finite() && p[1].is_finite())
            .take(MAX_MARKS)
            .map(|p| on_surface(t, p[0] as f64, p[1] as f64))
            .collect();
    }

    pub fn fail_marks(&self) -> &[Vec3] {
        &self.fail_marks
    }

    /// Where the terrain drawn has a step a wheel cannot roll over, on the surface.
    pub fn step_marks(&self) -> &[Vec3] {
        &self.step_marks
    }

    pub fn env(&self) -> &Env {
        &self.env
    }

    /// The terrain driven.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    /// The terrain to draw: a drag's preview, else the terrain driven.
    pub fn display_terrain(&self) -> &Terrain {
        self.preview.as_ref().unwrap_or(&self.terrain)
    }

    /// Bumped whenever the terrain drawn changes.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The last step's info (exact values).
    pub fn info(&self) -> &StepInfo {
        &self.ep.info
    }

    /// The 41 × 41 grid the agent sees now (row-major, ±1).
    pub fn grid(&self) -> &[f32] {
        &self.ep.obs.grid[..]
    }

    /// The trail driven; while a replay shows step k, up to step k.
    pub fn trail(&self) -> &[Vec3] {
        let end = self.replay_at.map_or(self.trail.len(), |k| (k + 1).min(self.trail.len()));
        &self.trail[..end]
    }

    /// The episode's trace from step `from` on.
    pub fn trace_since(&self, from: usize) -> &[TraceSample] {
        self.trace.get(from..).unwrap_or(&[])
    }

    /// The path a baseline follows (empty for the PID and the actor).
    pub fn planned_path(&self) -> &[Vec3] {
        self.plan.as_ref().map_or(&[], |p| &p.path[..])
    }

    /// The scene for the renderer: the present, or the step a replay shows.
    pub fn snapshot(&self) -> Snapshot {
        match self.replay_frame() {
            Some(f) => Snapshot::of_frame(&self.env, f, &self.unoccluded),
            None => Snapshot::capture(&self.env, &self.ep.obs.grid, &self.unoccluded),
        }
    }

    /// The ghost's scene and trail, if a second controller drives (while a
    /// replay shows step k, the ghost at its step k, or its end if sooner).
    pub fn ghost_scene(&self) -> Option<(Snapshot, &[Vec3])> {
        let g = self.ghost.as_ref()?;
        match self.replay_at {
            Some(k) if !g.frames.is_empty() => {
                let k = k.min(g.frames.len() - 1);
                let trail = &g.trail[..(k + 1).min(g.trail.len())];
                Some((Snapshot::of_frame(&g.env, &g.frames[k], &self.unoccluded), trail))
            }
            _ => Some((Snapshot::capture(&g.env, &g.ep.obs.grid, &self.unoccluded), &g.trail[..])),
        }
    }

    /// Steps of the episode recorded for replay (the start is step 0).
    pub fn recorded_steps(&self) -> usize {
        self.frames.len()
    }

    /// Shows recorded step `step` in the views instead of the present
    /// (past the last recorded: the last); `None` shows the present again.
    /// Returns the step shown. Stepping or a reset ends the replay.
    pub fn set_replay(&mut self, step: Option<usize>) -> Option<usize> {
        self.replay_at = step.and_then(|k| self.frames.len().checked_sub(1).map(|last| k.min(last)));
        self.replay_at
    }

    /// The recorded step the views show, `None` while they show the present.
    pub fn replay_step(&self) -> Option<usize> {
        self.replay_at
    }

    /// The frame a replay shows.
    pub fn replay_frame(&self) -> Option<&Frame> {
        self.frames.get(self.replay_at?)
    }

    /// Whether the replay shows the episode's last step (the whole
    /// episode recorded, and it over).
    fn replay_at_end(&self) -> bool {
        let whole = self.frames.len() as u64 > self.ep.info.steps;
        self.ep.is_over() && whole && self.replay_at.is_some_and(|k| k + 1 == self.frames.len())
    }

    /// What the replay shows, `None` while the views show the present.
    pub fn replay_readout(&self) -> Option<ReplayReadout> {
        let k = self.replay_at?;
        let i = &self.frames.get(k)?.info;
        let termination = if self.replay_at_end() { self.ep.end } else { i.termination };
        Some(ReplayReadout {
            step: k as u64,
            recorded: self.frames.len() as u64,
            t_s: i.t_s,
            distance_m: i.distance_m,
            x_m: i.rear_contact_m.x,
            y_m: i.rear_contact_m.y,
            front_x_m: i.front_contact_m.x,
            front_y_m: i.front_contact_m.y,
            lean_rad: i.roll_from_vertical_rad,
            speed_mps: i.bike.speed_mps,
            termination: termination.map(|t| t.as_str()),
        })
    }

    /// How far into its fall the bike is drawn `t_s` after the episode
    /// ended in one ([`ends_in_fall`]), with its lean at the end; `None`
    /// while it runs or after another end. Off the runway it drops to the
    /// canyon floor. A replay draws the fall only at the episode's last
    /// step.
    pub fn fall_pose(&self, t_s: f64) -> Option<(f32, FallPose)> {
        if self.replay_at.is_some() && !self.replay_at_end() {
            return None;
        }
        let end = self.ep.end?;
        if !ends_in_fall(end) {
            return None;
        }
        let i = &self.ep.info;
        let drop_m = if end == Termination::FellOff { i.surface_z_m - self.terrain.ground_z_m() } else { 0.0 };
        let lean = i.roll_from_vertical_rad as f32;
        Some((lean, FallPose::at(t_s as f32, lean, drop_m as f32)))
    }

    /// What the readout shows now.
    pub fn readout(&self) -> Readout {
        let i = &self.ep.info;
        let b = &i.bike;
        Readout {
            t_s: i.t_s,
            steps: i.steps,
            distance_m: i.distance_m,
            max_distance_m: i.max_distance_m,
            x_m: i.rear_contact_m.x,
            y_m: i.rear_contact_m.y,
            heading_rad: i.heading_rad,
            termination: self.ep.end.map(|t| t.as_str()),
            done: self.ep.is_over(),
            completed: self.ep.end == Some(Termination::Finished),
            ended_in_fall: self.ep.end.is_some_and(ends_in_fall),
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
            ghost: self.ghost.as_ref().map(|g| GhostReadout {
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

    /// Mean time of one actor inference on the current observation, in the
    /// units of `clock` (`n` runs, at least one); errors when no actor is
    /// loaded. The caller brings the clock (the core has none).
    pub fn time_actor(&self, n: u32, clock: impl Fn() -> f64) -> Result<f64, String> {
        let bytes = self.actor_onnx.as_deref().ok_or("no TD3 actor is loaded")?;
        let mut actor = OnnxActor::from_bytes(bytes).map_err(|e| e.to_string())?;
        let n = n.max(1);
        let t0 = clock();
        for _ in 0..n {
            actor.torque_nm(&self.ep.obs.grid, &self.ep.obs.s_b).map_err(|e| e.to_string())?;
        }
        Ok((clock() - t0) / n as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sttw_core::control::{LaneKeeper, LeanPid, LeanPidParams};
    use sttw_core::env::run_episode;

    #[test]
    fn evaluate_gives_what_run_episode_gives_seed_by_seed() {
        let s = PageSession::new().unwrap();
        let cell = s.evaluate("pid", Scenario::Force, 3, 5).unwrap();
        assert!(!cell.deterministic, "the force draws from the seed");
        let runs = cell.runs;
        let mut env = Env::new(builtin("training").unwrap(), EnvParams::default(), Scenario::Force).unwrap();
        let mut pid = LaneKeeper::from_start(env.info(), LeanPid::new(LeanPidParams::default()));
        for (k, r) in runs.iter().enumerate() {
            let out = run_episode(&mut env, &mut pid, 5 + k as u64, false).unwrap();
            assert_eq!((r.seed, r.termination, r.distance_m), (5 + k as u64, out.termination.as_str(), out.distance_m));
            let front = env.info().front_contact_m;
            assert_eq!((r.x_m, r.y_m), (front.x, front.y), "the end is the front wheel's contact");
            assert_eq!(r.feature.is_some(), !r.completed, "a failure is put down to a feature");
        }
        assert!(s.evaluate("pid", Scenario::None, 0, 0).is_err());
        assert!(s.evaluate("pid", Scenario::None, 2, u64::MAX).is_err(), "seeds would wrap");
        assert!(s.evaluate("nope", Scenario::None, 1, 0).is_err());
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
        let mut s = PageSession::with_terrain(terrain.clone()).unwrap();
        let runs = s.evaluate("rrt", Scenario::None, 2, 7).unwrap().runs;
        assert_eq!(runs.iter().map(|r| r.distance_m).collect::<Vec<_>>(), want, "the evaluation");
        // The page's own runs: RRT* picked, then reset with each seed.
        assert!(s.set_controller("rrt").is_ok());
        for (seed, want) in [(8, want[1]), (7, want[0])] {
            s.reset(seed);
            s.run().unwrap();
            assert_eq!(s.info().distance_m, want, "the page's run, seed {seed}");
        }
        // The ghost plans from the seed too.
        s.set_controller("pid").unwrap();
        s.set_ghost(Some("rrt")).unwrap();
        s.reset(8);
        s.run().unwrap();
        assert_eq!(s.readout().ghost.unwrap().distance_m, want[1], "the ghost, seed 8");
    }

    #[test]
    fn a_ghost_drives_as_it_would_alone_and_runs_on_after_the_first_ends() {
        let mut alone = PageSession::new().unwrap();
        alone.run().unwrap();
        let pid_end = alone.info().distance_m;
        let mut s = PageSession::new().unwrap();
        s.set_ghost(Some("pid")).unwrap();
        // The first run ends at once: the ghost still drives to its end.
        s.ep.end = Some(Termination::Collided);
        s.run().unwrap();
        let g = s.readout().ghost.unwrap();
        assert_eq!((g.distance_m, g.termination), (pid_end, Some("fell_off")));
        let g_steps = s.ghost.as_ref().unwrap().ep.info.steps;
        assert!(s.ghost_scene().is_some_and(|(_, trail)| trail.len() as u64 == g_steps + 1));
        s.set_ghost(None).unwrap();
        assert!(s.readout().ghost.is_none() && s.ghost_scene().is_none());
    }

    #[test]
    fn a_fall_is_drawn_only_after_a_failing_end() {
        let mut s = PageSession::new().unwrap();
        assert!(s.fall_pose(1.0).is_none(), "running");
        assert!(!s.readout().ended_in_fall);
        s.run().unwrap();
        assert_eq!(s.readout().termination, Some("fell_off"));
        assert!(s.readout().ended_in_fall);
        let (_, f) = s.fall_pose(2.0).unwrap();
        assert!(f.lean_rad.abs() > 1.4 && f.drop_m > 2.5, "{f:?}");
        s.ep.end = Some(Termination::TimeLimit);
        assert!(s.fall_pose(2.0).is_none() && !s.readout().ended_in_fall, "the time limit is no fall");
    }

    #[test]
    fn the_trace_and_trail_hold_a_sample_a_step_and_start_again_on_reset() {
        let mut s = PageSession::new().unwrap();
        assert_eq!((s.trace_since(0).len(), s.trail().len()), (1, 1), "the start");
        assert_eq!(s.step(10).unwrap(), 10);
        assert_eq!((s.trace_since(0).len(), s.trail().len()), (11, 11));
        assert_eq!(s.trace_since(4).len(), 7);
        assert!(s.trace_since(100).is_empty(), "past the end: nothing, no panic");
        assert!((s.trace_since(10)[0].t_s - 10.0 * s.env().params().control_dt_s()).abs() < 1e-12);
        s.reset(1);
        assert_eq!((s.trace_since(0).len(), s.trail().len()), (1, 1));
    }

    #[test]
    fn an_edit_says_what_it_added_and_a_refused_one_changes_nothing() {
        let mut s = PageSession::new().unwrap();
        let (pieces, obstacles) = (s.terrain().spec().pieces.len(), s.terrain().spec().obstacles.len());
        let road = s.edit(&Edit::AddRoad).unwrap();
        assert_eq!(road, Some(Item { kind: ItemKind::Piece, index: pieces }));
        let post = s.edit(&Edit::AddObstacle { x_m: 40.0, y_m: 0.0, occludes: false }).unwrap();
        assert_eq!(post, Some(Item { kind: ItemKind::Obstacle, index: obstacles }));
        let moved = s.edit(&Edit::Move { kind: ItemKind::Obstacle, index: obstacles, dx_m: 1.0, dy_m: 0.0 });
        assert_eq!(moved, Ok(None));
        let before = s.terrain().to_json();
        let g = s.generation();
        assert!(s.edit(&Edit::Delete { kind: ItemKind::Obstacle, index: 99 }).is_err());
        assert_eq!((s.terrain().to_json(), s.generation()), (before, g), "nothing changed");
    }

    #[test]
    fn a_preview_is_drawn_but_not_driven_until_dropped() {
        let mut s = PageSession::new().unwrap();
        let edit = Edit::AddObstacle { x_m: 40.0, y_m: 0.0, occludes: false };
        let g = s.generation();
        s.preview_edit(&edit).unwrap();
        assert!(s.generation() > g, "the renderer sees a new terrain");
        assert_eq!(s.display_terrain().spec().obstacles.len(), s.terrain().spec().obstacles.len() + 1);
        s.end_preview();
        assert_eq!(s.display_terrain().to_json(), s.terrain().to_json());
    }

    #[test]
    fn marks_sit_on_the_surface_or_the_floor_and_skip_bad_points() {
        let mut s = PageSession::new().unwrap();
        let start = s.terrain().start();
        s.set_fail_marks(&[start.x_m as f32, start.y_m as f32, f32::NAN, 0.0, 0.0, 500.0, 1.0]);
        let m = s.fail_marks();
        assert_eq!(m.len(), 2, "the NaN pair is skipped, the odd value ignored");
        let z = s.terrain().surface_at(start.x_m, start.y_m).unwrap().z_m as f32;
        assert_eq!(m[0].z, z);
        assert_eq!(m[1].z, s.terrain().ground_z_m() as f32, "off the runway: the floor");
        assert!(s.step_marks().is_empty(), "training has no step");
    }

    #[test]
    fn the_scenario_labels_cover_the_cores_scenarios_in_order() {
        let names: Vec<_> = Scenario::ALL.iter().map(|s| s.as_str()).collect();
        assert_eq!(SCENARIOS.map(|s| s.name).to_vec(), names);
    }

    /// Every run of `controller` under `scenario` on `terrain`, seeds
    /// 0 … n − 1, as the core's evaluation makes them (no shortcut).
    fn core_runs(terrain: &Terrain, controller: &str, scenario: Scenario, n: u64) -> Vec<Run> {
        let job =
            Evaluation { driver: Driver { controller, actor_onnx: None }, scenario, seeds: Seeds::new(0, n).unwrap() };
        evaluate_runway(terrain, 0, &job, &mut NoObserver).unwrap()
    }

    #[test]
    fn a_cell_no_seed_changes_runs_once_and_the_core_agrees_it_is_one_run() {
        let terrain = builtin("test4").unwrap();
        let s = PageSession::with_terrain(terrain.clone()).unwrap();
        // What the page calls deterministic is: every seed drives the same run.
        for controller in ["pid", "apf", "ryou"] {
            assert!(!seed_matters(controller, Scenario::None));
            let runs = core_runs(&terrain, controller, Scenario::None, 3);
            let ends: Vec<_> = runs.iter().map(|r| (r.termination, r.distance_m, r.end_x_m, r.end_y_m)).collect();
            assert!(ends.iter().all(|e| *e == ends[0]), "{controller}: {ends:?}");
            let cell = s.evaluate(controller, Scenario::None, 25, 4).unwrap();
            assert!(cell.deterministic);
            assert_eq!(cell.runs.len(), 1, "{controller}: one run stands for the 25");
            assert_eq!((cell.runs[0].seed, cell.runs[0].distance_m), (4, runs[0].distance_m));
        }
        // And what it runs 25 times differs from seed to seed.
        for scenario in [Scenario::Actuator, Scenario::Force] {
            assert!(seed_matters("pid", scenario));
            let runs = core_runs(&terrain, "pid", scenario, 3);
            assert!(runs.iter().any(|r| r.distance_m != runs[0].distance_m), "pid under {scenario:?}");
            assert_eq!(s.evaluate("pid", scenario, 3, 0).unwrap().runs.len(), 3);
        }
        // Perception errors corrupt the grid, which only the actor reads:
        // the PID and the planners drive one run whatever the seed.
        for controller in ["pid", "apf"] {
            assert!(!seed_matters(controller, Scenario::Perception));
            let runs = core_runs(&terrain, controller, Scenario::Perception, 3);
            assert!(runs.iter().all(|r| r.distance_m == runs[0].distance_m), "{controller} under III");
        }
        assert!(seed_matters("td3", Scenario::Perception), "the actor sees the corrupted grid");
        assert!(seed_matters("rrt", Scenario::None), "RRT* plans from the seed");
        assert!(s.evaluate("pid", Scenario::None, 2, u64::MAX).is_err(), "the seeds asked for are checked");
    }

    #[test]
    fn failure_marks_go_when_the_controller_or_the_terrain_changes_not_the_scenario() {
        let mut s = PageSession::new().unwrap();
        let marked = |s: &mut PageSession| {
            s.set_fail_marks(&[30.0, 0.0]);
            assert_eq!(s.fail_marks().len(), 1);
        };
        marked(&mut s);
        s.set_scenario(Scenario::Force).unwrap();
        assert_eq!(s.fail_marks().len(), 1, "the same terrain and controller");
        s.set_controller("apf").unwrap();
        assert!(s.fail_marks().is_empty(), "another controller");
        marked(&mut s);
        s.edit(&Edit::AddObstacle { x_m: 40.0, y_m: 0.0, occludes: false }).unwrap();
        assert!(s.fail_marks().is_empty(), "an edited terrain");
        marked(&mut s);
        s.install(builtin("straight").unwrap()).unwrap();
        assert!(s.fail_marks().is_empty(), "another terrain");
    }

    #[test]
    fn a_replayed_instant_is_the_live_episode_at_that_step() {
        let mut s = PageSession::with_terrain(builtin("test4").unwrap()).unwrap();
        s.set_scenario(Scenario::Force).unwrap();
        s.set_ghost(Some("apf")).unwrap();
        s.reset(2);
        let live_at = |s: &PageSession| (s.snapshot(), *s.info(), s.ghost_scene().map(|(g, _)| g), s.trail().len());
        let mut live = vec![live_at(&s)];
        while s.step(1).unwrap() == 1 {
            // Once the main run is over the ghost drives on alone.
            if s.info().steps as usize == live.len() {
                live.push(live_at(&s));
            }
        }
        let steps = s.info().steps as usize;
        assert!(steps > 50, "a run long enough to tell steps apart: {steps}");
        assert_eq!(live.len(), steps + 1, "the main run's steps, the start included");
        assert_eq!(s.recorded_steps(), steps + 1);
        for (k, (snap, info, ghost, trail)) in live.iter().enumerate() {
            assert_eq!(s.set_replay(Some(k)), Some(k));
            assert_eq!(&s.snapshot(), snap, "the scene at step {k}");
            assert_eq!(&s.replay_frame().unwrap().info, info, "the state at step {k}");
            assert_eq!(s.ghost_scene().map(|(g, _)| g).as_ref(), ghost.as_ref(), "the ghost at step {k}");
            assert_eq!(s.trail().len(), *trail, "the trail up to step {k}");
            let r = s.replay_readout().unwrap();
            assert_eq!(
                (r.step, r.t_s, r.x_m, r.front_x_m),
                (k as u64, info.t_s, info.rear_contact_m.x, info.front_contact_m.x)
            );
            assert_eq!(s.fall_pose(1.0).is_some(), k == steps && s.readout().ended_in_fall, "the fall only at the end");
        }
        let end = s.readout();
        assert_eq!(s.set_replay(Some(usize::MAX)), Some(steps), "past the end: the end");
        assert_eq!(s.replay_readout().unwrap().termination, end.termination, "the replay ends as the run did");
        s.set_replay(None);
        assert!(s.replay_readout().is_none() && s.trail().len() == steps + 1, "the present again");
        s.set_replay(Some(3));
        s.reset(2);
        assert_eq!((s.replay_step(), s.recorded_steps()), (None, 1), "a new episode, a new record");
        s.set_replay(Some(3));
        s.step(1).unwrap();
        assert_eq!(s.replay_step(), None, "stepping goes on from the present");
    }

    #[test]
    fn the_replay_record_is_bounded_and_says_where_it_stops() {
        let frame = std::mem::size_of::<Frame>();
        assert!(2 * REPLAY_MAX_FRAMES * frame <= REPLAY_MAX_BYTES, "{frame} B a frame");
        let mut s = PageSession::new().unwrap();
        s.replay_max_frames = 10;
        s.reset(0);
        assert_eq!(s.step(30).unwrap(), 30);
        assert_eq!(s.recorded_steps(), 10);
        assert_eq!(s.frames.capacity(), 10, "no room kept past the bound");
        assert_eq!(s.set_replay(Some(25)), Some(9), "the last step recorded");
        assert_eq!(s.replay_readout().unwrap().step, 9);
        assert!(s.fall_pose(1.0).is_none());
        let mut fresh = PageSession::new().unwrap();
        assert_eq!(fresh.set_replay(Some(0)), Some(0), "the start is recorded");
        fresh.frames.clear();
        assert_eq!(fresh.set_replay(Some(0)), None, "nothing recorded: the present");
    }
}
