//! The phases: the water (`[fluid]`) and the optional air (`[air]`).

use super::{density_band, finite, non_negative, positive, Case, CaseError, Tank, WallModel};
use serde::{Deserialize, Serialize};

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

/// The light phase of a two-phase run: where the air is, and its own equation
/// of state and viscosity (terms/ and interaction.rs give the formulation).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Air {
    /// false: run single-phase, as if the table were absent (for comparisons:
    /// `--set air.enabled=false`).
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Thickness (m) of an air layer on the highest water surface; 0: none.
    #[serde(default)]
    pub layer: f64,
    /// Width (m) of the layer, centred on the body's keel (or the tank's middle);
    /// default: the tank's whole width.
    #[serde(default)]
    pub width: Option<f64>,
    /// Further air: boxes (`x`, `y`) or circles (`center`, `radius`), carved out
    /// of the water they overlap.
    #[serde(default)]
    pub region: Vec<AirRegion>,
    /// Reference density (kg/m^3), air at 20 C.
    #[serde(default = "default_air_rho0")]
    pub rho0: f64,
    /// Exponent of the air's Tait law (adiabatic air: 1.4).
    #[serde(default = "default_air_gamma")]
    pub gamma: f64,
    /// Speed of sound (m/s); default the water's c0 (one sound speed for both
    /// phases, Rezavand et al. 2020: the time step stays the water's). With
    /// 343 m/s, B = rho0 c0^2 / gamma = 1.0e5 Pa and the law is the adiabatic gas.
    #[serde(default)]
    pub c0: Option<f64>,
    /// Kinematic viscosity (m^2/s), air at 20 C.
    #[serde(default = "default_air_nu")]
    pub nu: f64,
    /// The pair terms across the interface: "riemann" (the default) or "plain"
    /// (the single-phase terms, for the failure test: the interface breaks up).
    #[serde(default)]
    pub interface: InterfaceForm,
    /// Background pressure X (Pa) added to both phases' laws,
    /// p = B [(rho / rho0)^gamma - 1] + X (Colagrossi & Landrini 2003): keeps a
    /// closed domain's pressures positive, against the tensile instability.
    /// 0 (the default) wherever a free surface or the air's open edge is at
    /// atmospheric pressure: X would push those particles outward.
    #[serde(default)]
    pub background_pressure: f64,
    /// Surface tension of the air-water interface (N/m); 0 (the default): none.
    /// Only scenes where capillarity matters need it (the Eotvos number
    /// rho g L^2 / sigma not large): a bubble, not a wedge entry.
    #[serde(default)]
    pub surface_tension: f64,
    /// Air density band (x air rho0) outside which the run is unstable: wider
    /// than the water's, since air is meant to compress.
    #[serde(default = "default_air_band")]
    pub density_band: [f64; 2],
    /// What sets the pressure of air that water or walls have sealed in:
    /// "soft" (the air's own Tait law above, as everywhere) or "adiabatic"
    /// (the cavity's volume under the adiabatic gas law about `atmosphere`;
    /// `cavities.rs`).
    #[serde(default)]
    pub cavities: CavityLaw,
    /// Absolute pressure (Pa) of the atmosphere, at which the air's gauge
    /// pressure is zero: the adiabatic law of sealed cavities is about it.
    #[serde(default = "default_atmosphere")]
    pub atmosphere: f64,
}

/// The pressure of sealed air (`air.cavities`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum CavityLaw {
    /// The air's own Tait law, particle by particle: with the default sound
    /// speed (the water's) some 70 times softer than air.
    #[default]
    Soft,
    /// Each sealed cavity at the pressure its volume gives under
    /// (p + p_atm) V^gamma = const, the air's local differences on top.
    Adiabatic,
}

/// How a pair of particles of different phases interacts.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum InterfaceForm {
    /// The acoustic Riemann pair pressure and velocity (Rezavand et al. 2020).
    #[default]
    Riemann,
    /// The single-phase (p_a + p_b) pressure and volume continuity of
    /// Colagrossi & Landrini (2003) without a stabiliser: with gravity the air
    /// next to the water feels the water's hydrostatic gradient, 830 g.
    Plain,
}

/// A region of air: a box or a circle.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct AirRegion {
    #[serde(default)]
    pub x: Option<[f64; 2]>,
    #[serde(default)]
    pub y: Option<[f64; 2]>,
    #[serde(default)]
    pub center: Option<[f64; 2]>,
    #[serde(default)]
    pub radius: Option<f64>,
}

impl AirRegion {
    pub fn contains(&self, p: [f64; 2]) -> bool {
        match (self.x, self.y, self.center, self.radius) {
            (Some(x), Some(y), _, _) => p[0] >= x[0] && p[0] < x[1] && p[1] >= y[0] && p[1] < y[1],
            (_, _, Some(c), Some(r)) => (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) < r * r,
            _ => false,
        }
    }

    /// The bounding box [x0, x1, y0, y1].
    pub fn bounds(&self) -> [f64; 4] {
        match (self.x, self.y, self.center, self.radius) {
            (Some(x), Some(y), _, _) => [x[0], x[1], y[0], y[1]],
            (_, _, Some(c), Some(r)) => [c[0] - r, c[0] + r, c[1] - r, c[1] + r],
            _ => [0.0; 4],
        }
    }
}

fn yes() -> bool {
    true
}

fn default_air_rho0() -> f64 {
    1.204
}
fn default_air_gamma() -> f64 {
    1.4
}
fn default_air_nu() -> f64 {
    1.5e-5
}
fn default_air_band() -> [f64; 2] {
    [0.2, 5.0]
}
fn default_atmosphere() -> f64 {
    101_325.0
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

impl Case {
    /// The water's equation of state, and what sets its speed of sound.
    pub(super) fn validate_fluid(&self) -> Result<(), CaseError> {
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
        let g = self.physics.gravity;
        let gmag = (g[0].powi(2) + g[1].powi(2)).sqrt();
        if f.c0.is_none() && f.max_speed.is_none() && gmag == 0.0 && self.body.is_none() {
            return Err(CaseError::new(
                "fluid.max_speed",
                "is needed to set c0 when gravity is zero (or give fluid.c0)",
            ));
        }
        Ok(())
    }

    pub(super) fn validate_air(&self, a: &Air, tank: &Tank) -> Result<(), CaseError> {
        let dx = self.resolution.dx;
        non_negative("air.layer", a.layer)?;
        if let Some(w) = a.width {
            positive("air.width", w)?;
        }
        positive("air.rho0", a.rho0)?;
        if a.rho0 >= self.fluid.rho0 {
            return Err(CaseError::new(
                "air.rho0",
                format!(
                    "{} kg/m^3 is not lighter than the water ({} kg/m^3)",
                    a.rho0, self.fluid.rho0
                ),
            ));
        }
        if !(a.gamma.is_finite() && a.gamma >= 1.0) {
            return Err(CaseError::new(
                "air.gamma",
                format!("must be at least 1, got {}", a.gamma),
            ));
        }
        if let Some(c) = a.c0 {
            positive("air.c0", c)?;
        }
        non_negative("air.nu", a.nu)?;
        non_negative("air.surface_tension", a.surface_tension)?;
        non_negative("air.background_pressure", a.background_pressure)?;
        density_band("air.density_band", a.density_band)?;
        positive("air.atmosphere", a.atmosphere)?;
        if self.physics.wall_model != WallModel::Adami {
            return Err(CaseError::new(
                "physics.wall_model",
                "a two-phase run needs \"adami\" walls: a DBC wall takes its pressure from \
                 the water's equation of state and would repel the air a thousand times too hard",
            ));
        }
        if a.layer == 0.0 && a.region.is_empty() {
            return Err(CaseError::new(
                "air",
                "has no air: give air.layer or an [[air.region]]",
            ));
        }
        if a.layer > 0.0 {
            if a.layer < dx {
                return Err(CaseError::new(
                    "air.layer",
                    format!("{} m is thinner than one spacing dx = {dx}", a.layer),
                ));
            }
            let top = self.water_top() + a.layer;
            if top > tank.height * (1.0 + 1e-9) {
                return Err(CaseError::new(
                    "air.layer",
                    format!(
                        "the layer's top at {top} m is above the tank's walls ({} m high)",
                        tank.height
                    ),
                ));
            }
        }
        let eps = 1e-9 * (tank.width + tank.height);
        for (i, r) in a.region.iter().enumerate() {
            let key = |k: &str| format!("air.region[{i}].{k}");
            match (r.x, r.y, r.center, r.radius) {
                (Some(x), Some(y), None, None) => {
                    finite(&key("x"), &x)?;
                    finite(&key("y"), &y)?;
                    if x[1] - x[0] < dx || y[1] - y[0] < dx {
                        return Err(CaseError::new(
                            key("x"),
                            format!("box {x:?} x {y:?} is empty or thinner than dx = {dx}"),
                        ));
                    }
                }
                (None, None, Some(c), Some(rad)) => {
                    finite(&key("center"), &c)?;
                    positive(&key("radius"), rad)?;
                    if rad < dx {
                        return Err(CaseError::new(
                            key("radius"),
                            format!("{rad} m is under one spacing dx = {dx}"),
                        ));
                    }
                }
                _ => {
                    return Err(CaseError::new(
                        key("x"),
                        "give a box (x and y) or a circle (center and radius), not both or part",
                    ))
                }
            }
            let [x0, x1, y0, y1] = r.bounds();
            if x0 < -eps || y0 < -eps || x1 > tank.width + eps || y1 > tank.height + eps {
                return Err(CaseError::new(
                    key(if r.center.is_some() { "center" } else { "x" }),
                    format!(
                        "region [{x0}, {x1}] x [{y0}, {y1}] lies outside the tank [0, {}] x [0, {}]",
                        tank.width, tank.height
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The air layer's box [x0, x1, y0, y1] on the highest water surface, if any.
    pub fn air_layer(&self) -> Option<[f64; 4]> {
        let a = self.air.as_ref().filter(|a| a.layer > 0.0)?;
        let tank = self.tank();
        let mid = self
            .body
            .as_ref()
            .and_then(|b| b.keel)
            .map_or(0.5 * tank.width, |k| k[0]);
        let (x0, x1) = match a.width {
            Some(w) => ((mid - 0.5 * w).max(0.0), (mid + 0.5 * w).min(tank.width)),
            None => (0.0, tank.width),
        };
        let top = self.water_top();
        Some([x0, x1, top, top + a.layer])
    }

    /// Whether a point is in the air (layer or regions) of a two-phase case.
    pub fn in_air(&self, p: [f64; 2]) -> bool {
        let Some(a) = &self.air else {
            return false;
        };
        let in_layer = self
            .air_layer()
            .is_some_and(|b| p[0] >= b[0] && p[0] < b[1] && p[1] >= b[2] && p[1] < b[3]);
        in_layer || a.region.iter().any(|r| r.contains(p))
    }

    /// The air's speed of sound: given, or the water's.
    pub fn air_c0(&self) -> Option<f64> {
        self.air.as_ref().map(|a| a.c0.unwrap_or_else(|| self.c0()))
    }
}
