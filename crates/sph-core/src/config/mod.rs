//! The case description: what a case file (TOML) deserialises into.
//!
//! Every key has a documented default (docs/case-keys.md); unknown keys are
//! rejected. Reading files is not done here: `sph-io` parses TOML and applies
//! command-line overrides, then calls [`Case::validate`].

use serde::{Deserialize, Serialize};

mod body;
mod fluid;
mod levels;
mod numerics;
mod physics;
mod scene;
pub use body::*;
pub use fluid::*;
pub use levels::*;
pub use numerics::*;
pub use physics::*;
pub use scene::*;
use scene::{validate_damping, validate_pulse, validate_water};

/// A whole scene. SI units throughout.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    #[serde(default)]
    pub scene: SceneInfo,
    /// The tank; optional in a body scene, where [`Case::resolve`] sizes it.
    #[serde(default)]
    pub tank: Option<Tank>,
    #[serde(default)]
    pub water: Vec<WaterBlock>,
    /// A rigid body moving through the water (optional).
    #[serde(default)]
    pub body: Option<Body>,
    /// Sizing of the water around a body, when no tank is given.
    #[serde(default)]
    pub sea: Sea,
    /// Damping (sponge) zones along the tank's sides, absorbing sound waves.
    #[serde(default)]
    pub damping: Vec<DampingZone>,
    /// A vertical symmetry plane: model half the scene at half the cost.
    #[serde(default)]
    pub symmetry: Symmetry,
    /// An initial acoustic pulse in the water (for absorbing-boundary tests).
    #[serde(default)]
    pub pulse: Option<Pulse>,
    pub resolution: Resolution,
    #[serde(default)]
    pub physics: Physics,
    #[serde(default)]
    pub fluid: Fluid,
    /// An air phase: present, the run is two-phase; absent (the default), the
    /// water's free surface is at zero pressure and nothing models the air.
    #[serde(default)]
    pub air: Option<Air>,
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

/// A density band [lo, hi] x rho0 must bracket 1.
fn density_band(key: &str, [lo, hi]: [f64; 2]) -> Result<(), CaseError> {
    if lo > 0.0 && lo < 1.0 && hi > 1.0 && hi.is_finite() {
        Ok(())
    } else {
        Err(CaseError::new(
            key,
            format!("must be [lo, hi] with 0 < lo < 1 < hi, got [{lo}, {hi}]"),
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
    /// The symmetry plane's x, when enabled.
    pub fn symmetry_plane(&self) -> Option<f64> {
        if !self.symmetry.enabled {
            return None;
        }
        self.symmetry
            .x
            .or_else(|| self.body.as_ref().and_then(|b| b.keel).map(|k| k[0]))
    }

    /// The tank of a resolved case.
    pub fn tank(&self) -> &Tank {
        self.tank.as_ref().expect("a validated case has a tank")
    }

    /// The end time of a resolved case (s).
    pub fn end_time(&self) -> f64 {
        self.time.end.expect("a validated case has an end time")
    }

    /// Check values that the types cannot: signs, ranges, geometry. The case
    /// must be resolved first ([`Case::resolve`]).
    pub fn validate(&self) -> Result<(), CaseError> {
        let Some(tank) = self.tank.as_ref() else {
            return Err(CaseError::new(
                "tank",
                "is missing (required unless the case has a [body])",
            ));
        };
        let Some(end) = self.time.end else {
            return Err(CaseError::new("time.end", "is missing"));
        };
        let dx = self.resolution.dx;
        self.resolution.validate()?;
        self.validate_levels()?;
        density_band("physics.density_band", self.physics.density_band)?;
        tank.validate(dx)?;
        validate_water(&self.water, tank, dx)?;
        self.physics.validate()?;
        self.validate_fluid()?;
        if let Some(a) = &self.air {
            self.validate_air(a, tank)?;
        }
        self.time.validate(end)?;
        self.output.validate()?;
        validate_damping(&self.damping, tank)?;
        validate_pulse(self.pulse.as_ref())?;
        self.validate_body(tank)
    }

    /// Settings that are valid but likely to spoil the result, as messages.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = self.physics.warnings();
        let open_top = !self
            .tank
            .as_ref()
            .is_some_and(|t| t.walls.contains(&Side::Top));
        if open_top
            && self
                .air
                .as_ref()
                .is_some_and(|a| a.background_pressure > 0.0)
        {
            w.push(
                "air.background_pressure: the tank has an open top, so the scene has a free \
                 surface (or the air an open edge), which a background pressure pushes outward"
                    .to_string(),
            );
        }
        if let (Some(a), Some(c)) = (self.air.as_ref(), self.air_c0()) {
            let (soft, real) = (a.rho0 * c * c, a.gamma * a.atmosphere);
            if a.cavities == CavityLaw::Soft && soft < 0.5 * real {
                w.push(format!(
                    "air.cavities: \"soft\" air is {:.0} times softer than air at the \
                     atmosphere's pressure (rho0 c0^2 = {:.0} Pa against gamma p_atm = {:.0} Pa), \
                     so the pressure of any air the water seals in will be wrong; \
                     \"adiabatic\" gives sealed cavities the gas law",
                    real / soft,
                    soft,
                    real
                ));
            }
        }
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
    /// the highest water surface, or the fastest initial block velocity if larger;
    /// with a body, at least the Wagner wetting speed dc/dt = kappa V (and V).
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
        let body = self.body.as_ref().map_or(0.0, |b| {
            let mut v = b.top_speed();
            if b.motion == MotionKind::Free {
                // Speed at first contact after falling from the keel's height.
                let drop = b.keel.map_or(0.0, |k| (k[1] - self.water_top()).max(0.0));
                v = (v * v + 2.0 * self.gravity_magnitude() * drop).sqrt();
            }
            v * b.speed_factor().max(1.0)
        });
        fall.max(init).max(body)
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
        self.tank()
            .layers
            .unwrap_or_else(|| (2.0 * self.resolution.h_over_dx - 1e-9).ceil() as usize)
    }

    /// Particles the scene will have, estimated from the water's area and the
    /// walls' length before any is made (within a few per cent).
    pub fn estimated_particles(&self) -> f64 {
        let dx = self.resolution.dx;
        let water: f64 = self
            .water
            .iter()
            .map(|w| (w.x[1] - w.x[0]) * (w.y[1] - w.y[0]))
            .sum::<f64>()
            / (dx * dx);
        let walls = self.tank.as_ref().map_or(0.0, |t| {
            2.0 * (t.width + t.height) / dx * self.wall_layers() as f64
        });
        // Air: the layer, and the regions (an over-estimate where they are carved
        // out of water).
        let air = self.air.as_ref().map_or(0.0, |a| {
            let layer = self
                .tank
                .as_ref()
                .and(self.air_layer())
                .map_or(0.0, |b| (b[1] - b[0]) * (b[3] - b[2]));
            let regions: f64 = a
                .region
                .iter()
                .map(|r| {
                    let [x0, x1, y0, y1] = r.bounds();
                    let box_area = (x1 - x0) * (y1 - y0);
                    if r.radius.is_some() {
                        box_area * std::f64::consts::FRAC_PI_4
                    } else {
                        box_area
                    }
                })
                .sum();
            (layer + regions) / (dx * dx)
        });
        water + walls + air
    }

    /// Layers of body particles: given, or enough to fill the kernel support.
    pub fn body_layers(&self) -> usize {
        self.body
            .as_ref()
            .and_then(|b| b.layers)
            .unwrap_or_else(|| (2.0 * self.resolution.h_over_dx - 1e-9).ceil() as usize)
    }

    pub fn frame_interval(&self) -> f64 {
        self.output.frame_interval.unwrap_or(self.end_time() / 20.0)
    }

    /// Body-probe sampling interval: given, or a hundredth of the run.
    pub fn probe_interval(&self) -> f64 {
        self.output
            .probe_interval
            .unwrap_or_else(|| self.end_time() / 100.0)
    }

    pub fn series_every(&self) -> usize {
        self.output.series_every.unwrap_or(10)
    }
}
