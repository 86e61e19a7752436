//! The two controllers compared, behind one small interface.

pub mod computed_torque;
pub mod fuzzy_fnn;

use nalgebra::Vector2;

use super::integrator::ArmState;
use super::trajectory::Reference;

/// A joint-torque controller sampled once per step. Returns the *requested* torque; the Lab
/// clamps it (in one place) before the plant sees it.
pub trait Controller {
    /// Torque requested at time `t` for state `s` and reference `r` (N·m).
    fn torque(&mut self, t: f64, s: &ArmState, r: &Reference) -> Vector2<f64>;

    /// The compensator output added to the reference (rad), for controllers that have one.
    fn tau_fn(&self) -> Option<[f64; 2]> {
        None
    }

    /// False once any learned or internal quantity is no longer finite.
    fn is_finite(&self) -> bool {
        true
    }
}
