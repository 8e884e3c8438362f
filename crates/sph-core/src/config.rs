//! The case description: what a case file (TOML) deserialises into.
//!
//! Every key has a documented default (docs/case-keys.md); unknown keys are
//! rejected. Reading files is not done here: `sph-io` parses TOML and applies
//! command-line overrides, then calls [`Case::validate`].

use serde::{Deserialize, Serialize};

mod physics;
pub use physics::*;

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
    /// How a single-phase neighbour pass takes its pairs (`interaction`).
    #[serde(default)]
    pub pair_loop: PairLoop,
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

/// Body shapes.

#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// A symmetric wedge, keel down, with optional vertical sides above the knuckles.
    #[default]
    Wedge,
}

/// How a surface probe reads the pressure (probes.rs).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum ProbeMethod {
    /// A kernel-weighted linear fit of the water's pressure beyond the first
    /// particle layer, evaluated on the surface itself.
    #[default]
    Linear,
    /// The Shepard (kernel) average at `probe_offset` dx into the water.
    Shepard,
}

/// How the body moves.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// Straight down at `speed`.
    #[default]
    Constant,
    /// Velocity interpolated linearly in `velocity_table`.
    Table,
    /// Moved by the water, gravity and `external_force` (Newton's second law for
    /// the degrees of freedom in `free`), from an initial downward `speed`.
    Free,
}

/// A degree of freedom of a free body.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Dof {
    X,
    Y,
    Rotation,
}

impl Dof {
    pub fn name(self) -> &'static str {
        match self {
            Dof::X => "x",
            Dof::Y => "y",
            Dof::Rotation => "rotation",
        }
    }
}

fn default_free() -> Vec<Dof> {
    vec![Dof::Y]
}

/// A rigid body of boundary particles (same wall model as the tank).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Body {
    #[serde(default)]
    pub shape: Shape,
    /// Deadrise angle: between a face and the horizontal (degrees).
    pub deadrise_deg: f64,
    /// Half-breadth: keel to knuckle, horizontally (m).
    pub half_breadth: f64,
    /// Height of the vertical sides above the knuckles (m); 0 for none.
    #[serde(default)]
    pub side_height: f64,
    /// Keel position at t = 0 (m); default: the middle of the water, at its surface.
    #[serde(default)]
    pub keel: Option<[f64; 2]>,
    #[serde(default)]
    pub motion: MotionKind,
    /// Entry speed, downward positive (m/s), for constant motion.
    #[serde(default)]
    pub speed: f64,
    /// Rows [t, vx, vy] (s, m/s) for table motion, t increasing.
    #[serde(default)]
    pub velocity_table: Vec<[f64; 3]>,
    /// Layers of body particles; default: enough to fill the kernel support.
    #[serde(default)]
    pub layers: Option<usize>,
    /// Distance of the pressure probes from the surface, into the fluid, in dx.
    #[serde(default = "default_probe_offset")]
    pub probe_offset: f64,
    /// How the probes read the surface pressure: "linear" or "shepard".
    #[serde(default)]
    pub probe_method: ProbeMethod,
    /// Fraction of the half-breadth wetted (Wagner) at the default end time.
    #[serde(default = "default_wetted_fraction")]
    pub wetted_fraction: f64,
    /// Pressure gauges fixed on the surface: distances (m) along it from the
    /// keel, positive up the right half, negative up the left; written to
    /// gauges.csv every series row.
    #[serde(default)]
    pub gauges: Vec<f64>,
    /// Mass per metre of span (kg/m), for free motion.
    #[serde(default)]
    pub mass: Option<f64>,
    /// Moment of inertia about the centre of mass per metre of span (kg m),
    /// for free motion with "rotation" free.
    #[serde(default)]
    pub inertia: Option<f64>,
    /// Centre of mass relative to the keel (m); default: the centroid of the
    /// section (wedge and sides, uniformly filled).
    #[serde(default)]
    pub centre_of_mass: Option<[f64; 2]>,
    /// Degrees of freedom a free body moves in; the others are held fixed.
    #[serde(default = "default_free")]
    pub free: Vec<Dof>,
    /// Constant external force and moment on a free body: [fx, fy, mz]
    /// (N/m, N/m, N m/m; mz anticlockwise), added to gravity and the water.
    #[serde(default)]
    pub external_force: [f64; 3],
    /// A free body keeps its initial velocity until this time (s), as a drop rig
    /// holds its model before letting go; the water settles around it meanwhile.
    #[serde(default)]
    pub release_time: f64,
}

fn default_probe_offset() -> f64 {
    0.5
}
fn default_wetted_fraction() -> f64 {
    0.8
}

/// The water around a body when the case gives no tank: a rectangle of still
/// water with walls at the sides and bottom, sized in units of the final
/// wetted half-width c_end (default 8 c_end wide, 3 c_end deep).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Sea {
    /// Width of the water (m).
    #[serde(default)]
    pub width: Option<f64>,
    /// Depth of the water (m).
    #[serde(default)]
    pub depth: Option<f64>,
}

impl Body {
    pub fn tan_beta(&self) -> f64 {
        self.deadrise_deg.to_radians().tan()
    }

    /// Wagner's kappa = pi / (2 tan beta): c = kappa V t.
    pub fn kappa(&self) -> f64 {
        std::f64::consts::FRAC_PI_2 / self.tan_beta()
    }

    /// The largest downward entry speed of the motion (m/s); for a free body,
    /// the initial speed.
    pub fn entry_speed(&self) -> f64 {
        match self.motion {
            MotionKind::Constant | MotionKind::Free => self.speed,
            MotionKind::Table => self
                .velocity_table
                .iter()
                .map(|r| -r[2])
                .fold(0.0, f64::max),
        }
    }

    /// Height of the knuckle above the keel (m).
    pub fn knuckle_rise(&self) -> f64 {
        self.half_breadth * self.tan_beta()
    }

    /// Area of the whole section, wedge and sides (m^2).
    pub fn section_area(&self) -> f64 {
        let (b, r) = (self.half_breadth, self.knuckle_rise());
        b * r + 2.0 * b * self.side_height
    }

    /// Centre of mass relative to the keel (m): given, or the section's centroid
    /// (triangle at 2/3 of the rise, sides' rectangle at its middle).
    pub fn centre_of_mass(&self) -> [f64; 2] {
        if let Some(c) = self.centre_of_mass {
            return c;
        }
        let (b, r, s) = (self.half_breadth, self.knuckle_rise(), self.side_height);
        let (a_tri, a_side) = (b * r, 2.0 * b * s);
        let y = (a_tri * 2.0 * r / 3.0 + a_side * (r + 0.5 * s)) / (a_tri + a_side);
        [0.0, y]
    }

    pub fn is_free(&self, d: Dof) -> bool {
        self.motion == MotionKind::Free && self.free.contains(&d)
    }

    /// Velocity (vx, vy) at time t (for a free body: at t = 0).
    pub fn velocity(&self, t: f64) -> [f64; 2] {
        match self.motion {
            MotionKind::Constant | MotionKind::Free => [0.0, -self.speed],
            MotionKind::Table => {
                let tab = &self.velocity_table;
                let k = tab.partition_point(|r| r[0] <= t);
                if k == 0 {
                    [tab[0][1], tab[0][2]]
                } else if k == tab.len() {
                    [tab[k - 1][1], tab[k - 1][2]]
                } else {
                    let (a, b) = (tab[k - 1], tab[k]);
                    let s = (t - a[0]) / (b[0] - a[0]);
                    [a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])]
                }
            }
        }
    }

    /// Acceleration at time t (piecewise constant for a table; for a free body,
    /// zero: its acceleration comes from the forces).
    pub fn acceleration(&self, t: f64) -> [f64; 2] {
        match self.motion {
            MotionKind::Constant | MotionKind::Free => [0.0, 0.0],
            MotionKind::Table => {
                let tab = &self.velocity_table;
                let k = tab.partition_point(|r| r[0] <= t);
                if k == 0 || k == tab.len() {
                    [0.0, 0.0]
                } else {
                    let (a, b) = (tab[k - 1], tab[k]);
                    let dt = b[0] - a[0];
                    [(b[1] - a[1]) / dt, (b[2] - a[2]) / dt]
                }
            }
        }
    }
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
    /// Fill in what a body scene derives from its body: the tank and water (from
    /// `[sea]`), the keel position, the end time. A no-op for other scenes.
    pub fn resolve(&mut self) -> Result<(), CaseError> {
        if self.air.as_ref().is_some_and(|a| !a.enabled) {
            self.air = None;
        }
        let Some(body) = self.body.clone() else {
            return Ok(());
        };
        check_body(&body)?;
        let c_end = body.wetted_fraction * body.half_breadth;
        if self.tank.is_none() {
            if !self.water.is_empty() {
                return Err(CaseError::new(
                    "water",
                    "give [tank] with the water blocks, or neither (then [sea] sizes the water)",
                ));
            }
            let w = self.sea.width.unwrap_or(8.0 * c_end);
            let d = self.sea.depth.unwrap_or(3.0 * c_end);
            positive("sea.width", w)?;
            positive("sea.depth", d)?;
            self.sea = Sea {
                width: Some(w),
                depth: Some(d),
            };
            let above = body.knuckle_rise() + body.side_height + body.half_breadth;
            let air = self.air.as_ref().map_or(0.0, |a| a.layer);
            self.tank = Some(Tank {
                width: w,
                height: d + above.max(air),
                walls: default_walls(),
                layers: None,
                free_slip: vec![],
            });
            self.water = vec![WaterBlock {
                x: [0.0, w],
                y: [0.0, d],
                velocity: [0.0, 0.0],
            }];
        }
        let b = self.body.as_mut().expect("checked above");
        if b.keel.is_none() {
            let tank = self.tank.as_ref().expect("set above");
            let top = self.water.iter().map(|w| w.y[1]).fold(0.0, f64::max);
            b.keel = Some([0.5 * tank.width, top]);
        }
        if self.time.end.is_none() {
            if body.motion != MotionKind::Constant {
                return Err(CaseError::new(
                    "time.end",
                    "is needed unless the body moves at constant speed",
                ));
            }
            // Wagner: c = kappa V t, so c_end is wetted at t = c_end / (kappa V).
            self.time.end = Some(c_end / (body.kappa() * body.speed));
        }
        Ok(())
    }

    fn validate_air(&self, a: &Air, tank: &Tank) -> Result<(), CaseError> {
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
        positive("resolution.dx", dx)?;
        positive("resolution.h_over_dx", self.resolution.h_over_dx)?;
        density_band("physics.density_band", self.physics.density_band)?;
        if !(0.5..=3.0).contains(&self.resolution.h_over_dx) {
            return Err(CaseError::new(
                "resolution.h_over_dx",
                format!("must lie in [0.5, 3], got {}", self.resolution.h_over_dx),
            ));
        }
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
            let eps = 1e-9 * (tank.width + tank.height);
            if w.x[0] < -eps
                || w.y[0] < -eps
                || w.x[1] > tank.width + eps
                || w.y[1] > tank.height + eps
            {
                return Err(CaseError::new(
                    key("x"),
                    format!(
                        "block x = {:?}, y = {:?} lies outside the tank [0, {}] x [0, {}]",
                        w.x, w.y, tank.width, tank.height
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
        self.physics.validate()?;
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
        if let Some(a) = &self.air {
            self.validate_air(a, tank)?;
        }
        let t = &self.time;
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
        if let Some(fi) = self.output.frame_interval {
            positive("output.frame_interval", fi)?;
        }
        if let Some(pi) = self.output.probe_interval {
            positive("output.probe_interval", pi)?;
        }

        if self.output.series_every == Some(0) {
            return Err(CaseError::new("output.series_every", "must be at least 1"));
        }
        if t.verlet_euler_every == 0 {
            return Err(CaseError::new(
                "time.verlet_euler_every",
                "must be at least 1",
            ));
        }
        for (i, z) in self.damping.iter().enumerate() {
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
            let first_mean = self.damping[..i]
                .iter()
                .find(|o| o.relax_to == RelaxTo::Mean);
            if let (RelaxTo::Mean, Some(o)) = (z.relax_to, first_mean) {
                if o.mean_time != z.mean_time {
                    return Err(CaseError::new(
                        key("mean_time"),
                        "zones that relax to the mean share one running mean: give them the same mean_time",
                    ));
                }
            }
            if self.damping[..i].iter().any(|o| o.side == z.side) {
                return Err(CaseError::new(
                    key("side"),
                    format!("{:?} has two damping zones", z.side),
                ));
            }
        }
        if let Some(p) = &self.pulse {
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
        for (i, q) in self.output.probes.iter().enumerate() {
            finite(&format!("output.probes[{i}]"), q)?;
        }
        if let Some(b) = &self.body {
            check_body(b)?;
            if self.symmetry.enabled && b.gauges.iter().any(|&g| g < 0.0) {
                return Err(CaseError::new(
                    "body.gauges",
                    "a negative position lies on the left half, which the symmetry plane \
                     leaves out; give its mirror image (the same distance, positive)",
                ));
            }
            let e = b.external_force;
            let sideways =
                b.is_free(Dof::X) || b.is_free(Dof::Rotation) || e[0] != 0.0 || e[2] != 0.0;
            if self.symmetry.enabled && sideways {
                return Err(CaseError::new(
                    "body.free",
                    "with a symmetry plane the body can only move in y (and take no \
                     sideways force or moment); disable [symmetry] for x or rotation",
                ));
            }
            let [kx, ky] = b.keel.unwrap_or([0.5 * tank.width, 0.0]);
            finite("body.keel", &[kx, ky])?;
            let half = b.half_breadth + b.layers.unwrap_or(3) as f64 * dx;
            if kx - half < 0.0 || kx + half > tank.width || ky < 0.0 || ky > tank.height {
                return Err(CaseError::new(
                    "body.keel",
                    format!(
                        "the body (keel at ({kx}, {ky}), half-breadth {}) does not fit in the tank [0, {}] x [0, {}]",
                        b.half_breadth, tank.width, tank.height
                    ),
                ));
            }
            if b.half_breadth < 4.0 * dx {
                return Err(CaseError::new(
                    "body.half_breadth",
                    format!(
                        "{} is under 4 particle spacings (dx = {dx})",
                        b.half_breadth
                    ),
                ));
            }
        }
        Ok(())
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
            let mut v = b.entry_speed();
            if b.motion == MotionKind::Free {
                // Speed at first contact after falling from the keel's height.
                let drop = b.keel.map_or(0.0, |k| (k[1] - self.water_top()).max(0.0));
                v = (v * v + 2.0 * self.gravity_magnitude() * drop).sqrt();
            }
            v * b.kappa().max(1.0)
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

fn check_body(b: &Body) -> Result<(), CaseError> {
    let beta = b.deadrise_deg;
    if !(beta.is_finite() && beta > 0.0 && beta < 90.0) {
        return Err(CaseError::new(
            "body.deadrise_deg",
            format!("must lie strictly between 0 and 90 degrees, got {beta}"),
        ));
    }
    positive("body.half_breadth", b.half_breadth)?;
    non_negative("body.side_height", b.side_height)?;
    if !(0.0..=2.0).contains(&b.probe_offset) {
        return Err(CaseError::new(
            "body.probe_offset",
            format!("must lie in [0, 2] spacings, got {}", b.probe_offset),
        ));
    }
    let reach = b.half_breadth / b.deadrise_deg.to_radians().cos() + b.side_height;
    for (k, &g) in b.gauges.iter().enumerate() {
        if !(g.is_finite() && g.abs() <= reach) {
            return Err(CaseError::new(
                "body.gauges",
                format!(
                    "gauge {k} at {g} m is off the wetted surface, which reaches {reach:.4} m \
                     from the keel along each half (face and side)"
                ),
            ));
        }
    }
    if !(b.wetted_fraction > 0.0 && b.wetted_fraction <= 1.0) {
        return Err(CaseError::new(
            "body.wetted_fraction",
            format!("must lie in (0, 1], got {}", b.wetted_fraction),
        ));
    }
    if let Some(l) = b.layers {
        if l == 0 || l > 20 {
            return Err(CaseError::new(
                "body.layers",
                format!("must lie in 1..=20, got {l}"),
            ));
        }
    }
    if b.motion != MotionKind::Free {
        let set = b.mass.is_some()
            || b.inertia.is_some()
            || b.centre_of_mass.is_some()
            || b.external_force != [0.0; 3]
            || b.release_time != 0.0;
        if set {
            return Err(CaseError::new(
                "body.motion",
                "mass, inertia, centre_of_mass, external_force and release_time need motion = \"free\"",
            ));
        }
    }
    match b.motion {
        MotionKind::Constant => positive("body.speed", b.speed)?,
        MotionKind::Free => {
            non_negative("body.speed", b.speed)?;
            match b.mass {
                Some(m) => positive("body.mass", m)?,
                None => {
                    return Err(CaseError::new(
                        "body.mass",
                        "is needed for motion = \"free\"",
                    ))
                }
            }
            match (b.inertia, b.free.contains(&Dof::Rotation)) {
                (Some(i), _) => positive("body.inertia", i)?,
                (None, true) => {
                    return Err(CaseError::new(
                        "body.inertia",
                        "is needed when \"rotation\" is free",
                    ))
                }
                (None, false) => {}
            }
            for (i, d) in b.free.iter().enumerate() {
                if b.free[..i].contains(d) {
                    return Err(CaseError::new(
                        format!("body.free[{i}]"),
                        format!("\"{}\" is listed twice", d.name()),
                    ));
                }
            }
            if let Some(c) = b.centre_of_mass {
                finite("body.centre_of_mass", &c)?;
            }
            finite("body.external_force", &b.external_force)?;
            non_negative("body.release_time", b.release_time)?;
        }
        MotionKind::Table => {
            if b.velocity_table.is_empty() {
                return Err(CaseError::new("body.velocity_table", "is empty"));
            }
            for (i, r) in b.velocity_table.iter().enumerate() {
                finite(&format!("body.velocity_table[{i}]"), r)?;
                if i > 0 && r[0] <= b.velocity_table[i - 1][0] {
                    return Err(CaseError::new(
                        format!("body.velocity_table[{i}]"),
                        "times must increase",
                    ));
                }
            }
            if b.entry_speed() <= 0.0 {
                return Err(CaseError::new(
                    "body.velocity_table",
                    "never moves the body downward",
                ));
            }
        }
    }
    Ok(())
}
