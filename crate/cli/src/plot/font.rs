//! The one font every plot uses, shipped with the crate so plots render the
//! same on any machine (DejaVu Sans, Bitstream Vera licence, see
//! `assets/fonts/DejaVu-LICENSE.txt`).

use plotters::style::FontStyle;
use std::sync::Once;

static REGISTER: Once = Once::new();
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the font as "sans-serif" (once per process). Call before drawing.
pub fn ensure_font() {
    REGISTER.call_once(|| {
        // The bytes are a valid TrueType file checked in with the crate; a
        // failure here would make text invisible, not crash a plot.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, DEJAVU_SANS);
    });
}
