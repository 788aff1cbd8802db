//! The two conversions every binding uses: a Rust error to a thrown
//! JavaScript value, and a Rust value to a plain JavaScript one.

use serde::Serialize;
use wasm_bindgen::JsValue;

/// An error as the string JavaScript catches (the page shows it as it is).
pub fn js_err(msg: impl std::fmt::Display) -> JsValue {
    JsValue::from_str(&msg.to_string())
}

/// `value` as the plain JavaScript value `JSON.parse` of its JSON would
/// give: objects for structs and maps, `null` for `None`, numbers for
/// integers (a u64 past 2^53 is refused: such fields serialise as f64).
pub fn to_js<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, JsValue> {
    value.serialize(&serde_wasm_bindgen::Serializer::json_compatible()).map_err(js_err)
}
