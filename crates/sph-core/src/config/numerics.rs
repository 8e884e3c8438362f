//! How the scene is discretised and advanced: the resolution, the time
//! stepping and the output schedule.

use super::{finite, positive, CaseError};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Resolution {
    /// Particle spacing (m).
    pub dx: f64,
    /// Smoothing length over spacing; the kernel support is 2h.
    #[serde(default = "default_h_over_dx")]
    pub h_over_dx: f64,
    /// How a single-phase neighbour pass takes its pairs (`interaction`).
    #[serde(default)]
    pub pair_loop: PairLoop,
    /// Resolution levels (1: uniform): level l has the spacing 2^l dx and
    /// the smoothing length 2^l h (`levels.rs`).
    #[serde(default = "one_level")]
    pub levels: u8,
    /// Boxes of the finer levels; elsewhere the particles are of the
    /// coarsest level.
    #[serde(default)]
    pub zone: Vec<super::Zone>,
    /// Width of the band inside a finer zone where a particle's smoothing
    /// length rises to the coarser level's at the zone's edge, in units of
    /// that coarser h (`levels.rs`).
    #[serde(default = "default_transition")]
    pub transition: f64,
    /// Passes relaxing the water near the interfaces between levels into
    /// balance before the run (`levels::Relax`); 0 (the default): none.
    #[serde(default = "default_relax_steps")]
    pub relax_steps: usize,
    /// Particles change level where they cross a zone's edge: split into
    /// four entering a finer zone, four merged into one leaving it
    /// (`adapt.rs`); off: each keeps the level it starts with.
    #[serde(default)]
    pub adapt: bool,
}

fn default_relax_steps() -> usize {
    0
}

fn default_transition() -> f64 {
    4.0
}

fn one_level() -> u8 {
    1
}

/// The neighbour loop of the single-phase passes. Both give the same results
/// up to round-off, on any thread count.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum PairLoop {
    /// Each pair within a block of cell rows once, for both particles.
    #[default]
    Half,
    /// Each particle over all its neighbours (each pair twice).
    Gather,
}

fn default_h_over_dx() -> f64 {
    1.3
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// Simulated end time (s); in a wedge-entry scene, by default the time at
    /// which the Wagner wetted half-width reaches `body.wetted_fraction` of the
    /// half-breadth.
    #[serde(default)]
    pub end: Option<f64>,
    /// Acoustic CFL number: dt <= cfl h / (c0 + |v|max) (Adami et al. 2012 use 0.25).
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Force limit: dt <= cfl_force sqrt(h / |a|max).
    #[serde(default = "default_cfl")]
    pub cfl_force: f64,
    /// Viscous limit: dt <= cfl_visc h^2 / nu.
    #[serde(default = "default_cfl_visc")]
    pub cfl_visc: f64,
    /// Time integration scheme (`solver`).
    #[serde(default)]
    pub scheme: Scheme,
    /// Verlet only: one step in this many is an Euler step, which ties the
    /// scheme's two leapfrog chains together (DualSPHysics uses 40).
    #[serde(default = "default_verlet_euler_every")]
    pub verlet_euler_every: u64,
}

/// How the solver advances a step.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// Position Verlet with the density drifted like a position: symplectic for
    /// the acoustic pair, two neighbour passes per step.
    #[default]
    Symplectic,
    /// The same position Verlet in one fused neighbour pass per step: v and
    /// rho by the midpoint rule, their rates from one pass at the half step,
    /// where the continuity's velocity and the pressure's density are
    /// predicted from the last two passes' rates (`solver`, `predictor`).
    SymplecticFused,
    /// The leapfrog of Verlet (1967) as in DualSPHysics (Crespo et al. 2015):
    /// v^{n+1} = v^{n-1} + (dt_{n-1} + dt_n) a^n from one neighbour pass per step.
    Verlet,
}

fn default_verlet_euler_every() -> u64 {
    40
}

fn default_cfl() -> f64 {
    0.25
}
fn default_cfl_visc() -> f64 {
    0.125
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Simulated time between particle frames (s); default end / 20.
    #[serde(default)]
    pub frame_interval: Option<f64>,
    /// Steps between rows of the global time series; default 10.
    #[serde(default)]
    pub series_every: Option<usize>,
    /// Simulated time between body-probe samples (/body in results.h5 and
    /// cp.csv); default end / 100.
    #[serde(default)]
    pub probe_interval: Option<f64>,
    /// Fixed points (m) where the pressure is sampled every series row, into
    /// DIR/probes.csv.
    #[serde(default)]
    pub probes: Vec<[f64; 2]>,
}

impl Resolution {
    pub(super) fn validate(&self) -> Result<(), CaseError> {
        positive("resolution.dx", self.dx)?;
        positive("resolution.h_over_dx", self.h_over_dx)?;
        if !(0.5..=3.0).contains(&self.h_over_dx) {
            return Err(CaseError::new(
                "resolution.h_over_dx",
                format!("must lie in [0.5, 3], got {}", self.h_over_dx),
            ));
        }
        Ok(())
    }
}

impl Time {
    /// The end time (given, or resolved from the body) and the CFL numbers.
    pub(super) fn validate(&self, end: f64) -> Result<(), CaseError> {
        let t = self;
        positive("time.end", end)?;
        for (k, v) in [
            ("time.cfl", t.cfl),
            ("time.cfl_force", t.cfl_force),
            ("time.cfl_visc", t.cfl_visc),
        ] {
            positive(k, v)?;
            if v > 2.0 {
                return Err(CaseError::new(k, format!("must not exceed 2, got {v}")));
            }
        }
        if t.verlet_euler_every == 0 {
            return Err(CaseError::new(
                "time.verlet_euler_every",
                "must be at least 1",
            ));
        }
        Ok(())
    }
}

impl Output {
    pub(super) fn validate(&self) -> Result<(), CaseError> {
        if let Some(fi) = self.frame_interval {
            positive("output.frame_interval", fi)?;
        }
        if let Some(pi) = self.probe_interval {
            positive("output.probe_interval", pi)?;
        }

        if self.series_every == Some(0) {
            return Err(CaseError::new("output.series_every", "must be at least 1"));
        }
        for (i, q) in self.probes.iter().enumerate() {
            finite(&format!("output.probes[{i}]"), q)?;
        }
        Ok(())
    }
}
