//! Wall time for the trainer's counters (`wall_time_s`, the update
//! shares), on every target the trainer runs on: natively std's
//! `Instant`; in WebAssembly (the playground's "Teach it this runway"),
//! where std has no clock (`Instant::now` panics on
//! wasm32-unknown-unknown), JavaScript's `Date.now()`, which a page and a
//! Web Worker both have.

/// Seconds since it was started.
#[derive(Debug, Clone, Copy)]
pub struct Stopwatch {
    #[cfg(not(target_arch = "wasm32"))]
    start: std::time::Instant,
    #[cfg(target_arch = "wasm32")]
    start_ms: f64,
}

/// Milliseconds in a second (`Date.now()` counts milliseconds).
#[cfg(target_arch = "wasm32")]
const MS_PER_S: f64 = 1e3;

impl Stopwatch {
    pub fn start() -> Self {
        #[cfg(not(target_arch = "wasm32"))]
        return Self { start: std::time::Instant::now() };
        #[cfg(target_arch = "wasm32")]
        return Self { start_ms: js_sys::Date::now() };
    }

    /// Seconds since [`start`](Self::start).
    pub fn elapsed_s(&self) -> f64 {
        #[cfg(not(target_arch = "wasm32"))]
        return self.start.elapsed().as_secs_f64();
        #[cfg(target_arch = "wasm32")]
        return (js_sys::Date::now() - self.start_ms) / MS_PER_S;
    }
}
