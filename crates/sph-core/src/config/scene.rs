//! Where the water is: the tank, its water blocks, the symmetry plane, the
//! damping zones along its sides and an optional initial acoustic pulse.

use super::{finite, positive, CaseError};
use serde::{Deserialize, Serialize};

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
    /// Walls that stay free-slip when `physics.wall_slip` is "no_slip" (a
    /// benchmark with no-slip floor and free-slip sides).
    #[serde(default)]
    pub free_slip: Vec<Side>,
}

pub(super) fn default_walls() -> Vec<Side> {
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

/// A vertical symmetry plane x = x0. Only the side x >= x0 is modelled; the
/// other side is its mirror image (cells::Mirror). Particles on the plane
/// count half. Requires a scene that is symmetric about the plane.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Symmetry {
    #[serde(default)]
    pub enabled: bool,
    /// The plane's x (m); default: the keel of the body.
    #[serde(default)]
    pub x: Option<f64>,
}

/// Pulse shapes.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PulseShape {
    /// p' = A exp(-(((x - x0) . n) / w)^2), with u' = p' / (rho0 c0) n: a plane
    /// wave travelling along n only.
    Plane,
    /// p' = A exp(-(|x - x0| / w)^2), at rest: a cylindrical wave spreading out.
    Cylinder,
}

/// A Gaussian pressure pulse added to the initial water (linear acoustics:
/// rho' = p'/c0^2).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Pulse {
    pub shape: PulseShape,
    /// Centre (m).
    pub center: [f64; 2],
    /// Direction of travel, for a plane pulse (normalised internally).
    #[serde(default = "default_direction")]
    pub direction: [f64; 2],
    /// Peak pressure (Pa).
    pub amplitude: f64,
    /// Gaussian half-width w (m).
    pub width: f64,
}

fn default_direction() -> [f64; 2] {
    [1.0, 0.0]
}

/// A damping zone along one side of the tank (see `damping.rs`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DampingZone {
    /// Which side of the tank: `left`, `right`, `bottom` or `top`.
    pub side: Side,
    /// Thickness of the zone (m); default 20 h.
    #[serde(default)]
    pub width: Option<f64>,
    /// Peak relaxation rate sigma_max (1/s); default 8 c0 / width.
    #[serde(default)]
    pub strength: Option<f64>,
    /// Exponent n of the ramp sigma = sigma_max (d / width)^n; default 2.
    #[serde(default = "default_profile")]
    pub profile: f64,
    /// What the velocity relaxes towards: rest, or the particle's own running mean.
    #[serde(default)]
    pub relax_to: RelaxTo,
    /// Time constant of the running mean (s), with `relax_to = "mean"`; default end / 8.
    #[serde(default)]
    pub mean_time: Option<f64>,
}

/// The velocity a damping zone relaxes the fluid towards.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum RelaxTo {
    /// Rest: the classic sponge.
    #[default]
    Rest,
    /// The particle's running mean over `mean_time`: the zone damps what
    /// changes faster (sound) and lets a slow flow through (see `damping.rs`).
    Mean,
}

fn default_profile() -> f64 {
    2.0
}

impl Tank {
    /// Sizes against the spacing, wall layers, free-slip sides.
    pub(super) fn validate(&self, dx: f64) -> Result<(), CaseError> {
        let tank = self;
        positive("tank.width", tank.width)?;
        positive("tank.height", tank.height)?;
        if tank.width < 4.0 * dx || tank.height < 4.0 * dx {
            return Err(CaseError::new(
                "resolution.dx",
                format!(
                    "{dx} is too coarse for a {} x {} tank (need at least 4 spacings across)",
                    tank.width, tank.height
                ),
            ));
        }
        let cells = (tank.width / dx) * (tank.height / dx);
        if cells > 5.0e8 {
            return Err(CaseError::new(
                "resolution.dx",
                format!("{dx} would put {cells:.2e} particles in the tank (limit 5e8)"),
            ));
        }
        for (i, s) in tank.free_slip.iter().enumerate() {
            if !tank.walls.contains(s) {
                return Err(CaseError::new(
                    format!("tank.free_slip[{i}]"),
                    format!("{s:?} has no wall (tank.walls = {:?})", tank.walls),
                ));
            }
        }
        if let Some(l) = tank.layers {
            if l == 0 || l > 20 {
                return Err(CaseError::new(
                    "tank.layers",
                    format!("must lie in 1..=20, got {l}"),
                ));
            }
        }
        Ok(())
    }
}

/// Each block non-empty, at least a spacing thick, inside the tank, and
/// overlapping no other.
pub(super) fn validate_water(water: &[WaterBlock], tank: &Tank, dx: f64) -> Result<(), CaseError> {
    if water.is_empty() {
        return Err(CaseError::new(
            "water",
            "the case has no water block (empty fluid)",
        ));
    }
    for (i, w) in water.iter().enumerate() {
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
        let eps = 1e-9 * (tank.width + tank.height);
        if w.x[0] < -eps || w.y[0] < -eps || w.x[1] > tank.width + eps || w.y[1] > tank.height + eps
        {
            return Err(CaseError::new(
                key("x"),
                format!(
                    "block x = {:?}, y = {:?} lies outside the tank [0, {}] x [0, {}]",
                    w.x, w.y, tank.width, tank.height
                ),
            ));
        }
        for (j, o) in water.iter().enumerate().skip(i + 1) {
            let overlap = w.x[0] < o.x[1] && o.x[0] < w.x[1] && w.y[0] < o.y[1] && o.y[0] < w.y[1];
            if overlap {
                return Err(CaseError::new(
                    key("x"),
                    format!("block overlaps water[{j}]"),
                ));
            }
        }
    }
    Ok(())
}

/// Widths, strengths and profiles; zones that share the running mean agree
/// on its time; one zone per side.
pub(super) fn validate_damping(damping: &[DampingZone], tank: &Tank) -> Result<(), CaseError> {
    for (i, z) in damping.iter().enumerate() {
        let key = |k: &str| format!("damping[{i}].{k}");
        if let Some(w) = z.width {
            positive(&key("width"), w)?;
            let span = match z.side {
                Side::Left | Side::Right => tank.width,
                Side::Bottom | Side::Top => tank.height,
            };
            if w > 0.5 * span {
                return Err(CaseError::new(
                    key("width"),
                    format!("{w} m is more than half the tank ({span} m across)"),
                ));
            }
        }
        if let Some(s) = z.strength {
            positive(&key("strength"), s)?;
        }
        if !(z.profile >= 1.0 && z.profile <= 4.0) {
            return Err(CaseError::new(
                key("profile"),
                format!("must lie in [1, 4], got {}", z.profile),
            ));
        }
        if let Some(tau) = z.mean_time {
            positive(&key("mean_time"), tau)?;
            if z.relax_to != RelaxTo::Mean {
                return Err(CaseError::new(
                    key("mean_time"),
                    "is the time of the running mean: it needs relax_to = \"mean\"",
                ));
            }
        }
        let first_mean = damping[..i].iter().find(|o| o.relax_to == RelaxTo::Mean);
        if let (RelaxTo::Mean, Some(o)) = (z.relax_to, first_mean) {
            if o.mean_time != z.mean_time {
                return Err(CaseError::new(
                    key("mean_time"),
                    "zones that relax to the mean share one running mean: give them the same mean_time",
                ));
            }
        }
        if damping[..i].iter().any(|o| o.side == z.side) {
            return Err(CaseError::new(
                key("side"),
                format!("{:?} has two damping zones", z.side),
            ));
        }
    }
    Ok(())
}

pub(super) fn validate_pulse(pulse: Option<&Pulse>) -> Result<(), CaseError> {
    if let Some(p) = pulse {
        finite("pulse.center", &p.center)?;
        finite("pulse.amplitude", &[p.amplitude])?;
        positive("pulse.width", p.width)?;
        let n = (p.direction[0].powi(2) + p.direction[1].powi(2)).sqrt();
        if !(n.is_finite() && n > 0.0) {
            return Err(CaseError::new(
                "pulse.direction",
                "must be a non-zero vector",
            ));
        }
    }
    Ok(())
}
