//! `Teacher`: the playground's "Teach it this runway" bound for
//! JavaScript (the page's teach worker, web/teach-worker.js, holds one).
//! The fine-tune itself is sttw-train's [`FineTune`], the trainer loop of
//! `sttw train` with no run directory; here its values are only converted.

use crate::js::{js_err, to_js};
use serde::Serialize;
use sttw_core::terrain::Terrain;
use sttw_train::{FineTune, FineTuneParams};
use wasm_bindgen::prelude::*;

/// A noise-free run, as the page's learning curve reads it.
#[derive(Debug, Serialize)]
struct EvalRun {
    distance_m: f64,
    termination: &'static str,
    completed: bool,
    #[serde(rename = "return")]
    episode_return: f64,
}

/// A fine-tune in progress, for the page's teach worker.
#[wasm_bindgen]
pub struct Teacher {
    fine_tune: FineTune,
}

#[wasm_bindgen]
impl Teacher {
    /// A fine-tune of the ONNX actor `actor` (as `sttw export` writes it)
    /// on the terrain `terrain_json`, from the critics file `critics`
    /// (`models/td3_critics.bin`; empty: fresh critics), with `params`
    /// (an object of [`FineTuneParams`]' fields; those left out take
    /// [`Teacher::default_params`]' values).
    #[wasm_bindgen(constructor)]
    pub fn new(terrain_json: &str, actor: &[u8], critics: &[u8], params: JsValue) -> Result<Teacher, JsValue> {
        let terrain = Terrain::from_json(terrain_json).map_err(js_err)?;
        let params: FineTuneParams = if params.is_undefined() || params.is_null() {
            FineTuneParams::default()
        } else {
            serde_wasm_bindgen::from_value(params).map_err(js_err)?
        };
        let critics = (!critics.is_empty()).then_some(critics);
        Ok(Self { fine_tune: FineTune::new(terrain, actor, critics, params).map_err(js_err)? })
    }

    /// The recipe's defaults (what the page shows before it starts).
    pub fn default_params() -> Result<JsValue, JsValue> {
        to_js(&FineTuneParams::default())
    }

    /// The recipe this fine-tune runs.
    pub fn params(&self) -> Result<JsValue, JsValue> {
        to_js(self.fine_tune.params())
    }

    /// Runs one training episode and the noise-free run after it:
    /// `FineTuneEpisode` (returns, distances, ends, steps, updates, losses,
    /// the actor's relative change, wall times).
    pub fn episode(&mut self) -> Result<JsValue, JsValue> {
        to_js(&self.fine_tune.episode().map_err(js_err)?)
    }

    /// A noise-free run of the actor as it is now (no training):
    /// `{distance_m, termination, completed, return}`.
    pub fn evaluate(&mut self) -> Result<JsValue, JsValue> {
        let r = self.fine_tune.evaluate().map_err(js_err)?;
        to_js(&EvalRun {
            distance_m: r.max_distance_m,
            termination: r.termination.as_str(),
            completed: r.completed,
            episode_return: r.episode_return,
        })
    }

    /// Episodes done.
    pub fn episodes(&self) -> u64 {
        self.fine_tune.episodes()
    }

    pub fn finished(&self) -> bool {
        self.fine_tune.finished()
    }

    /// ‖θ − θ₀‖ / ‖θ₀‖ of the actor against the start.
    pub fn actor_change(&self) -> f64 {
        self.fine_tune.actor_change()
    }

    /// The actor now as an ONNX model (`sttw eval --policy` loads it).
    pub fn actor_onnx(&self) -> Result<Vec<u8>, JsValue> {
        self.fine_tune.actor_onnx().map_err(js_err)
    }
}
