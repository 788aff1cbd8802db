//! A step's `info` as a Python dict: the fields of `sttw run --trace`
//! (`TraceRow`, same names, same units) plus the episode's bookkeeping, so
//! a Python trajectory compares with a CLI trace column by column.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use sttw_core::env::{StepInfo, TraceRow};

pub fn info_dict<'py>(py: Python<'py>, info: &StepInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let row = TraceRow::from_info(info, 0.0);
    d.set_item("t_s", row.t_s)?;
    d.set_item("steps", info.steps)?;
    d.set_item("distance_m", info.distance_m)?;
    d.set_item("max_distance_m", info.max_distance_m)?;
    d.set_item("termination", info.termination.map(|t| t.as_str()))?;
    d.set_item("x_m", row.x_m)?;
    d.set_item("y_m", row.y_m)?;
    d.set_item("front_x_m", row.front_x_m)?;
    d.set_item("front_y_m", row.front_y_m)?;
    d.set_item("heading_rad", row.heading_rad)?;
    d.set_item("speed_mps", row.speed_mps)?;
    d.set_item("steer_rad", row.steer_rad)?;
    d.set_item("roll_rad", row.roll_rad)?;
    d.set_item("yaw_rad", row.yaw_rad)?;
    d.set_item("steer_torque_nm", row.steer_torque_nm)?;
    d.set_item("lateral_force_n", info.lateral_force_n)?;
    d.set_item("surface_z_m", info.surface_z_m)?;
    d.set_item("c1", info.c1)?;
    Ok(d)
}
