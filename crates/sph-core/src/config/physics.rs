//! The `[physics]` table: kernel, pair terms, walls, and the optional
//! corrections of the pressure field (Riemann pair terms, particle shifting).

use super::{finite, non_negative, CaseError};
use crate::kernel::KernelKind;
use serde::{Deserialize, Serialize};

/// Density diffusion (delta-SPH) variants.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum DensityDiffusion {
    /// The classic WCSPH continuity equation.
    #[default]
    None,
    /// Molteni & Colagrossi (2009).
    Molteni,
    /// Molteni & Colagrossi with the hydrostatic part removed (Fourtakas et al. 2019),
    /// so that a still water column is not diffused towards uniform density.
    Fourtakas,
    /// Antuono et al. (2010): the Molteni term less the renormalised density
    /// gradients, so that any linear density field (hydrostatics among them) is
    /// left alone. One extra neighbour pass.
    Antuono,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallModel {
    /// Adami, Hu & Adams (2012): wall pressure extrapolated from the fluid.
    #[default]
    Adami,
    /// Dynamic boundary particles (Crespo et al. 2007): walls obey continuity.
    Dbc,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallSlip {
    /// No tangential stress from the wall (the default: the inviscid references).
    #[default]
    Free,
    /// No-slip through a ghost velocity 2 v_wall - v_fluid (Adami et al. 2012).
    NoSlip,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// Gravity (m/s^2).
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 2],
    #[serde(default)]
    pub kernel: KernelKind,
    /// Monaghan artificial viscosity coefficient alpha (0 disables).
    #[serde(default)]
    pub alpha: f64,
    /// Kinematic viscosity of the laminar term (m^2/s); 0 disables.
    #[serde(default = "default_nu")]
    pub nu: f64,
    /// XSPH coefficient eps (0 disables).
    #[serde(default)]
    pub xsph_eps: f64,
    #[serde(default)]
    pub density_diffusion: DensityDiffusion,
    /// delta of the density diffusion term.
    #[serde(default = "default_delta")]
    pub delta: f64,
    #[serde(default)]
    pub wall_model: WallModel,
    #[serde(default)]
    pub wall_slip: WallSlip,
    /// Fluid density band [lo, hi] (x rho0) outside which the run is stopped
    /// as unstable.
    #[serde(default = "default_density_band")]
    pub density_band: [f64; 2],
    /// Pair terms from the acoustic Riemann problem between the two particles,
    /// with the low-dissipation limiter (Zhang, Hu & Adams 2017), for
    /// fluid-fluid and fluid-wall pairs (`terms::riemann`).
    #[serde(default)]
    pub riemann: bool,
    #[serde(default)]
    pub shifting: Shifting,
    /// A of the shifting distance D = A h |v| dt (Skillen et al. 2013).
    #[serde(default = "default_shifting_coef")]
    pub shifting_coef: f64,
    #[serde(default)]
    pub shifting_correction: ShiftingCorrection,
}

/// What a shifted particle's fields do (`shifting.rs`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum ShiftingCorrection {
    /// The fields stay with the particle (as in DualSPHysics).
    #[default]
    None,
    /// The density follows the shift to first order, rho += grad rho . dr
    /// (the Taylor step of Lind et al. 2012), so that shifting does not
    /// carry density across a steep pressure gradient.
    Taylor,
}

/// Particle shifting (`shifting.rs`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Shifting {
    /// Particles move with the flow only.
    #[default]
    None,
    /// Fickian shifting (Lind et al. 2012) with the free-surface treatment of
    /// delta-plus-SPH (Sun et al. 2017): tangential only near the surface.
    Fickian,
    /// The same without the free-surface treatment: a failure mode, kept to
    /// show it (the surface particles are pushed out of the water).
    FickianNoSurface,
}

fn default_shifting_coef() -> f64 {
    2.0
}

fn default_density_band() -> [f64; 2] {
    [0.5, 2.0]
}

fn default_gravity() -> [f64; 2] {
    [0.0, -9.81]
}
fn default_nu() -> f64 {
    1.0e-6
}
fn default_delta() -> f64 {
    0.1
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            gravity: default_gravity(),
            kernel: KernelKind::default(),
            alpha: 0.0,
            nu: default_nu(),
            xsph_eps: 0.0,
            density_diffusion: DensityDiffusion::default(),
            delta: default_delta(),
            wall_model: WallModel::default(),
            wall_slip: WallSlip::default(),
            density_band: default_density_band(),
            riemann: false,
            shifting: Shifting::default(),
            shifting_coef: default_shifting_coef(),
            shifting_correction: ShiftingCorrection::default(),
        }
    }
}

impl Physics {
    /// The checks of the table's own keys (the density band is checked with
    /// the case, beside the air's).
    pub(super) fn validate(&self) -> Result<(), CaseError> {
        finite("physics.gravity", &self.gravity)?;
        non_negative("physics.alpha", self.alpha)?;
        non_negative("physics.nu", self.nu)?;
        non_negative("physics.delta", self.delta)?;
        if !(0.0..=1.0).contains(&self.xsph_eps) {
            return Err(CaseError::new(
                "physics.xsph_eps",
                format!("must lie in [0, 1], got {}", self.xsph_eps),
            ));
        }
        if !(self.shifting_coef.is_finite()
            && self.shifting_coef > 0.0
            && self.shifting_coef <= 10.0)
        {
            return Err(CaseError::new(
                "physics.shifting_coef",
                format!("must lie in (0, 10], got {}", self.shifting_coef),
            ));
        }
        if self.shifting_correction != ShiftingCorrection::None && self.shifting == Shifting::None {
            return Err(CaseError::new(
                "physics.shifting_correction",
                "corrects the shifted particles' density, but physics.shifting is \"none\"",
            ));
        }
        Ok(())
    }
}

impl Physics {
    /// Settings of the table that are valid but likely to spoil the result.
    pub(super) fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if self.shifting == Shifting::FickianNoSurface {
            w.push(
                "physics.shifting: fickian_no_surface shifts the free surface's particles out of \
                 the water (a failure mode, tests in shifting.rs); use \"fickian\""
                    .to_string(),
            );
        }
        if self.riemann && (self.alpha > 0.0 || self.density_diffusion != DensityDiffusion::None) {
            w.push(
                "physics.riemann: the Riemann terms bring their own dissipation; physics.alpha \
                 and physics.density_diffusion add to it (set 0 and \"none\" to use the \
                 Riemann terms alone)"
                    .to_string(),
            );
        }
        w
    }
}
