//! The simulation's numbers: the plant model and integrator, divergence found at the same step
//! with the same payload, property tests of validation and the controllers, and exports that
//! stay what they were (bit for bit between replays, within 1e-12 of the stored references).

#[path = "sim/determinism.rs"]
mod determinism;
#[path = "sim/divergence.rs"]
mod divergence;
#[path = "sim/model.rs"]
mod model;
#[path = "sim/props.rs"]
mod props;
#[path = "sim/realism.rs"]
mod realism;
#[path = "sim/regression.rs"]
mod regression;
