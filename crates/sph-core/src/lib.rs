//! sph-core: a 2D weakly-compressible SPH solver for free-surface flow.
//!
//! One small module per piece of physics: [`kernel`], [`eos`], the pair
//! [`terms`], the [`walls`], the [`timestep`] rule and the [`solver`]'s
//! integrators (with the fused scheme's [`predictor`]); [`cells`] is the
//! neighbour search. The core does no I/O.
#![forbid(unsafe_code)]

pub mod adapt;
pub mod body;
pub mod cavities;
pub mod cells;
pub mod config;
pub mod damping;
pub mod diagnostics;
pub mod domain;
pub mod eos;
pub mod interaction;
pub mod kernel;
pub mod levels;
pub mod outline;
pub mod params;
pub mod particles;
pub mod postprocess;
pub mod predictor;
pub mod probes;
pub mod reference;
pub mod scene;
pub mod shifting;
pub mod solver;
pub mod terms;
pub mod timestep;
pub mod walls;

pub use config::{Case, CaseError};
pub use diagnostics::Instability;
pub use particles::{Kind, Vec2};
pub use solver::{Frame, Simulation, State};
