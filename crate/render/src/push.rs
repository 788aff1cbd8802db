//! Pushing the bike by hand: a press on the drawn bike grabs it, and while
//! held it is pulled toward the pointer sideways, like a spring, with a
//! lateral force that enters the step as scenario II's does (the
//! environment's external lateral force), so the arrow and the plot show it.

use super::camera::{bike_under, CameraPose, Follow, Viewport};
use super::snapshot::Snapshot;
use glam::Vec2;

/// How the hand pushes, in one place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushParams {
    /// Force per metre the pointer is held beside the bike's frame, N/m.
    pub n_per_m: f32,
    /// The strongest push, N (scenario II's σ is 10 N).
    pub max_n: f32,
    /// How near the drawn bike a press grabs it, pixels.
    pub reach_px: f32,
}

pub const PUSH: PushParams = PushParams { n_per_m: 25.0, max_n: 60.0, reach_px: 14.0 };

/// Whether a press at canvas pixel `px` grabs the bike drawn with `pose`.
pub fn grabs_bike(pose: &CameraPose, vp: Viewport, snap: &Snapshot, px: Vec2) -> bool {
    bike_under(pose, vp, snap, px, PUSH.reach_px)
}

/// The lateral force, N (positive to the bike's right, the model's +y),
/// of a hand holding the bike at canvas pixel `px`: [`PUSH`]'s spring
/// from the frame's centre to where the pointer is at the frame's
/// height, across the bike. `None` where that is not on screen (the
/// pointer above the horizon).
pub fn hand_force_n(pose: &CameraPose, vp: Viewport, follow: &Follow, snap: &Snapshot, px: Vec2) -> Option<f32> {
    let com = snap.bike.rear_frame_com;
    let at = pose.hit_level(vp, px.x, px.y, com.z)?;
    let across_m = (at - com).dot(follow.right());
    across_m.is_finite().then(|| (across_m * PUSH.n_per_m).clamp(-PUSH.max_n, PUSH.max_n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{preset_pose, CameraMode};
    use sttw_core::env::{Env, EnvParams, Scenario};
    use sttw_core::terrain::builtin;

    #[test]
    fn holding_the_bike_to_its_right_pushes_it_right_in_proportion_up_to_the_limit() {
        let terrain = builtin("training").unwrap();
        let clear = crate::snapshot::unoccluded(&terrain);
        let mut env = Env::new(terrain, EnvParams::default(), Scenario::None).unwrap();
        let (obs, _) = env.reset(0);
        let snap = Snapshot::capture(&env, &obs.grid, &clear);
        let f = Follow::of(&snap, None);
        let vp = Viewport { x: 0.0, y: 0.0, w: 1000.0, h: 500.0 };
        let pose = preset_pose(CameraMode::Chase, &f);
        let com = snap.bike.rear_frame_com;
        let at = |m: f32| pose.project(vp, com + f.right() * m).unwrap();
        assert!(grabs_bike(&pose, vp, &snap, at(0.0)));
        assert!(hand_force_n(&pose, vp, &f, &snap, at(0.0)).unwrap().abs() < 1e-2);
        let right = hand_force_n(&pose, vp, &f, &snap, at(1.0)).unwrap();
        assert!((right - PUSH.n_per_m).abs() < 0.05, "1 m to the right: {right} N");
        let left = hand_force_n(&pose, vp, &f, &snap, at(-0.5)).unwrap();
        assert!((left + 0.5 * PUSH.n_per_m).abs() < 0.05, "0.5 m to the left: {left} N");
        assert_eq!(hand_force_n(&pose, vp, &f, &snap, at(100.0)), Some(PUSH.max_n));
        // Above the horizon there is no point to pull toward.
        assert_eq!(hand_force_n(&pose, vp, &f, &snap, Vec2::new(500.0, -1000.0)), None);
    }
}
