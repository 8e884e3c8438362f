//! The case description: what a case file (TOML) deserialises into.
//!
//! Every key has a documented default (docs/case-keys.md); unknown keys are
//! rejected. Reading files is not done here: `sph-io` parses TOML and applies
//! command-line overrides, then calls [`Case::validate`].

use crate::kernel::KernelKind;
use serde::{Deserialize, Serialize};

/// A whole scene. SI units throughout.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    #[serde(default)]
    pub scene: SceneInfo,
    pub tank: Tank,
    #[serde(default)]
    pub water: Vec<WaterBlock>,
    pub resolution: Resolution,
    #[serde(default)]
    pub physics: Physics,
    #[serde(default)]
    pub fluid: Fluid,
    pub time: Time,
    #[serde(default)]
    pub output: Output,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct SceneInfo {
    #[serde(default)]
    pub name: String,
    /// What the case shows or validates.
    #[serde(default)]
    pub description: String,
}

/// Which sides of the tank have walls.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Bottom,
    Left,
    Right,
    Top,
}

/// A rectangular tank whose inner bottom-left corner is the origin.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Tank {
    /// Inner width (m).
    pub width: f64,
    /// Inner height (m): the side walls' height.
    pub height: f64,
    /// Sides with a wall; default bottom, left and right (open top).
    #[serde(default = "default_walls")]
    pub walls: Vec<Side>,
    /// Layers of wall particles; default: enough to fill the kernel support, ceil(2h/dx).
    #[serde(default)]
    pub layers: Option<usize>,
}

fn default_walls() -> Vec<Side> {
    vec![Side::Bottom, Side::Left, Side::Right]
}

/// A rectangle of water, filled on a square lattice of spacing dx, in hydrostatic
/// equilibrium below its top.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaterBlock {
    /// [x_min, x_max] (m).
    pub x: [f64; 2],
    /// [y_min, y_max] (m).
    pub y: [f64; 2],
    /// Initial velocity (m/s), default at rest.
    #[serde(default)]
    pub velocity: [f64; 2],
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Resolution {
    /// Particle spacing (m).
    pub dx: f64,
    /// Smoothing length over spacing; the kernel support is 2h.
    #[serde(default = "default_h_over_dx")]
    pub h_over_dx: f64,
}

fn default_h_over_dx() -> f64 {
    1.3
}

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
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Reference density (kg/m^3).
    #[serde(default = "default_rho0")]
    pub rho0: f64,
    /// Tait exponent.
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Speed of sound (m/s); default c0_factor x max_speed.
    #[serde(default)]
    pub c0: Option<f64>,
    /// c0 / max_speed when c0 is not given (at least 10 for ~1 % density variation).
    #[serde(default = "default_c0_factor")]
    pub c0_factor: f64,
    /// Expected fastest flow speed (m/s); default sqrt(2 g H) with H the highest water.
    #[serde(default)]
    pub max_speed: Option<f64>,
}

fn default_rho0() -> f64 {
    1000.0
}
fn default_gamma() -> f64 {
    7.0
}
fn default_c0_factor() -> f64 {
    10.0
}

impl Default for Fluid {
    fn default() -> Self {
        Fluid {
            rho0: default_rho0(),
            gamma: default_gamma(),
            c0: None,
            c0_factor: default_c0_factor(),
            max_speed: None,
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// Simulated end time (s).
    pub end: f64,
    /// Acoustic CFL number: dt <= cfl h / (c0 + |v|max) (Adami et al. 2012 use 0.25).
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Force limit: dt <= cfl_force sqrt(h / |a|max).
    #[serde(default = "default_cfl")]
    pub cfl_force: f64,
    /// Viscous limit: dt <= cfl_visc h^2 / nu.
    #[serde(default = "default_cfl_visc")]
    pub cfl_visc: f64,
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
}

/// A problem with a case: the dotted key and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct CaseError {
    pub key: String,
    pub message: String,
}

impl CaseError {
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        CaseError {
            key: key.into(),
            message: message.into(),
        }
    }
}

fn positive(key: &str, v: f64) -> Result<(), CaseError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(CaseError::new(
            key,
            format!("must be a positive number, got {v}"),
        ))
    }
}

fn non_negative(key: &str, v: f64) -> Result<(), CaseError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(CaseError::new(
            key,
            format!("must be zero or positive, got {v}"),
        ))
    }
}

fn finite(key: &str, v: &[f64]) -> Result<(), CaseError> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(x) => Err(CaseError::new(key, format!("must be finite, got {x}"))),
        None => Ok(()),
    }
}

impl Case {
    /// Check values that the types cannot: signs, ranges, geometry.
    pub fn validate(&self) -> Result<(), CaseError> {
        let dx = self.resolution.dx;
        positive("resolution.dx", dx)?;
        positive("resolution.h_over_dx", self.resolution.h_over_dx)?;
        if !(0.5..=3.0).contains(&self.resolution.h_over_dx) {
            return Err(CaseError::new(
                "resolution.h_over_dx",
                format!("must lie in [0.5, 3], got {}", self.resolution.h_over_dx),
            ));
        }
        positive("tank.width", self.tank.width)?;
        positive("tank.height", self.tank.height)?;
        if self.tank.width < 4.0 * dx || self.tank.height < 4.0 * dx {
            return Err(CaseError::new(
                "resolution.dx",
                format!(
                    "{dx} is too coarse for a {} x {} tank (need at least 4 spacings across)",
                    self.tank.width, self.tank.height
                ),
            ));
        }
        let cells = (self.tank.width / dx) * (self.tank.height / dx);
        if cells > 5.0e8 {
            return Err(CaseError::new(
                "resolution.dx",
                format!("{dx} would put {cells:.2e} particles in the tank (limit 5e8)"),
            ));
        }
        if let Some(l) = self.tank.layers {
            if l == 0 || l > 20 {
                return Err(CaseError::new(
                    "tank.layers",
                    format!("must lie in 1..=20, got {l}"),
                ));
            }
        }
        if self.water.is_empty() {
            return Err(CaseError::new(
                "water",
                "the case has no water block (empty fluid)",
            ));
        }
        for (i, w) in self.water.iter().enumerate() {
            let key = |k: &str| format!("water[{i}].{k}");
            finite(&key("x"), &w.x)?;
            finite(&key("y"), &w.y)?;
            finite(&key("velocity"), &w.velocity)?;
            if w.x[1] <= w.x[0] || w.y[1] <= w.y[0] {
                return Err(CaseError::new(
                    key("x"),
                    format!("block is empty: x = {:?}, y = {:?}", w.x, w.y),
                ));
            }
            if w.x[1] - w.x[0] < dx || w.y[1] - w.y[0] < dx {
                return Err(CaseError::new(
                    key("x"),
                    format!(
                        "block {:?} x {:?} is thinner than one spacing dx = {dx}",
                        w.x, w.y
                    ),
                ));
            }
            let eps = 1e-9 * (self.tank.width + self.tank.height);
            if w.x[0] < -eps
                || w.y[0] < -eps
                || w.x[1] > self.tank.width + eps
                || w.y[1] > self.tank.height + eps
            {
                return Err(CaseError::new(
                    key("x"),
                    format!(
                        "block x = {:?}, y = {:?} lies outside the tank [0, {}] x [0, {}]",
                        w.x, w.y, self.tank.width, self.tank.height
                    ),
                ));
            }
            for (j, o) in self.water.iter().enumerate().skip(i + 1) {
                let overlap =
                    w.x[0] < o.x[1] && o.x[0] < w.x[1] && w.y[0] < o.y[1] && o.y[0] < w.y[1];
                if overlap {
                    return Err(CaseError::new(
                        key("x"),
                        format!("block overlaps water[{j}]"),
                    ));
                }
            }
        }
        let p = &self.physics;
        finite("physics.gravity", &p.gravity)?;
        non_negative("physics.alpha", p.alpha)?;
        non_negative("physics.nu", p.nu)?;
        non_negative("physics.delta", p.delta)?;
        if !(0.0..=1.0).contains(&p.xsph_eps) {
            return Err(CaseError::new(
                "physics.xsph_eps",
                format!("must lie in [0, 1], got {}", p.xsph_eps),
            ));
        }
        let f = &self.fluid;
        positive("fluid.rho0", f.rho0)?;
        positive("fluid.gamma", f.gamma)?;
        positive("fluid.c0_factor", f.c0_factor)?;
        if let Some(c0) = f.c0 {
            positive("fluid.c0", c0)?;
        }
        if let Some(v) = f.max_speed {
            positive("fluid.max_speed", v)?;
        }
        let gmag = (p.gravity[0].powi(2) + p.gravity[1].powi(2)).sqrt();
        if f.c0.is_none() && f.max_speed.is_none() && gmag == 0.0 {
            return Err(CaseError::new(
                "fluid.max_speed",
                "is needed to set c0 when gravity is zero (or give fluid.c0)",
            ));
        }
        let t = &self.time;
        positive("time.end", t.end)?;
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
        if let Some(fi) = self.output.frame_interval {
            positive("output.frame_interval", fi)?;
        }
        if self.output.series_every == Some(0) {
            return Err(CaseError::new("output.series_every", "must be at least 1"));
        }
        Ok(())
    }

    /// Settings that are valid but likely to spoil the result, as messages.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let ratio = self.c0() / self.max_speed();
        if ratio < 10.0 {
            w.push(format!(
                "fluid.c0: {:.3} m/s is only {ratio:.1} x the expected fastest speed {:.3} m/s; \
                 below 10 x, density errors beyond 1 % are expected (Monaghan 1994)",
                self.c0(),
                self.max_speed()
            ));
        }
        w
    }

    /// The highest water surface above the tank bottom (m).
    pub fn water_top(&self) -> f64 {
        self.water.iter().map(|w| w.y[1]).fold(0.0, f64::max)
    }

    pub fn gravity_magnitude(&self) -> f64 {
        let g = self.physics.gravity;
        (g[0] * g[0] + g[1] * g[1]).sqrt()
    }

    /// The expected fastest speed: given, or the free-fall speed sqrt(2 g H) from
    /// the highest water surface, or the fastest initial block velocity if larger.
    pub fn max_speed(&self) -> f64 {
        if let Some(v) = self.fluid.max_speed {
            return v;
        }
        let fall = (2.0 * self.gravity_magnitude() * self.water_top()).sqrt();
        let init = self
            .water
            .iter()
            .map(|w| (w.velocity[0].powi(2) + w.velocity[1].powi(2)).sqrt())
            .fold(0.0, f64::max);
        fall.max(init)
    }

    /// The speed of sound: given, or c0_factor x max_speed.
    pub fn c0(&self) -> f64 {
        self.fluid
            .c0
            .unwrap_or(self.fluid.c0_factor * self.max_speed())
    }

    pub fn h(&self) -> f64 {
        self.resolution.h_over_dx * self.resolution.dx
    }

    pub fn wall_layers(&self) -> usize {
        self.tank
            .layers
            .unwrap_or_else(|| (2.0 * self.resolution.h_over_dx - 1e-9).ceil() as usize)
    }

    pub fn frame_interval(&self) -> f64 {
        self.output.frame_interval.unwrap_or(self.time.end / 20.0)
    }

    pub fn series_every(&self) -> usize {
        self.output.series_every.unwrap_or(10)
    }
}
