//! The pure simulation core: no terminal, no files, no clock. Parameters and state in, records out.

pub mod controller;
pub mod disturbance;
pub mod fastmath;
pub mod fnn;
pub mod fuzzy;
pub mod integrator;
pub mod kind;
pub mod lab;
pub mod lanes;
pub mod metrics;
pub mod model;
pub mod param;
pub mod plant;
pub mod realism;
pub mod scenario;
pub mod sugeno;
pub mod trajectory;

pub use controller::Controller;
pub use kind::{ByController, ControllerKind};
pub use lab::{DivergenceCause, Lab, LabStep, Run, RunStatus, StepRecord};
pub use scenario::Scenario;
