//! The rigid body (`[body]`) and the sea sized around it (`[sea]`).

use super::scene::default_walls;
use super::{finite, non_negative, positive, Case, CaseError, Tank, WaterBlock};
use serde::{Deserialize, Serialize};

/// Body shapes.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// A symmetric wedge, keel down, with optional vertical sides above the
    /// knuckles (`deadrise_deg`, `half_breadth`, `side_height`).
    #[default]
    Wedge,
    /// A circular cylinder of `radius`, its lowest point at the keel.
    Circle,
    /// A closed polygon (`outline`, a CSV file, or `points`), in a frame whose
    /// origin is the keel.
    Outline,
}

impl Shape {
    pub fn name(self) -> &'static str {
        match self {
            Shape::Wedge => "wedge",
            Shape::Circle => "circle",
            Shape::Outline => "outline",
        }
    }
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
    /// Deadrise angle of a wedge: between a face and the horizontal (degrees).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deadrise_deg: Option<f64>,
    /// Half-breadth of a wedge: keel to knuckle, horizontally (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_breadth: Option<f64>,
    /// Height of a wedge's vertical sides above the knuckles (m); 0 for none.
    #[serde(default)]
    pub side_height: f64,
    /// Radius of a circle (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// The section of an outline body: a CSV file of x, y (m) in the body's
    /// frame (origin at the keel), either orientation; a relative path is
    /// relative to the case file. Read into `points` when the case is loaded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outline: Option<String>,
    /// The outline's vertices [x, y] (m), given inline or read from `outline`
    /// (when both are given, as in a run's resolved case.toml, these are used).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub points: Vec<[f64; 2]>,
    /// Keel position at t = 0 (m); default: the middle of the water, at its surface.
    #[serde(default)]
    pub keel: Option<[f64; 2]>,
    #[serde(default)]
    pub motion: MotionKind,
    /// Entry speed, downward positive (m/s), for constant motion.
    #[serde(default)]
    pub speed: f64,
    /// Constant velocity [vx, vy] (m/s), instead of `speed`: an oblique entry.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 2]>,
    /// Initial heel (degrees, anticlockwise): the section is turned by it
    /// about the keel before the run.
    #[serde(default)]
    pub heel_deg: f64,
    /// Rows [t, vx, vy] (s, m/s), or [t, vx, vy, omega] (omega in rad/s,
    /// anticlockwise, about the centre of mass) for table motion, t increasing.
    #[serde(default)]
    pub velocity_table: Vec<Vec<f64>>,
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
    /// The wedge's deadrise (degrees); 0 for other shapes.
    pub fn deadrise(&self) -> f64 {
        self.deadrise_deg.unwrap_or(0.0)
    }

    pub fn tan_beta(&self) -> f64 {
        self.deadrise().to_radians().tan()
    }

    /// Wagner's kappa = pi / (2 tan beta): c = kappa V t.
    pub fn kappa(&self) -> f64 {
        std::f64::consts::FRAC_PI_2 / self.tan_beta()
    }

    /// The checked outline of an outline body (points as given, dx as the
    /// shortest edge allowed).
    pub fn outline_shape(&self, dx: f64) -> Result<crate::outline::Outline, CaseError> {
        crate::outline::Outline::from_points(&self.points, dx)
            .map_err(|e| CaseError::new("body.points", e.to_string()))
    }

    /// Vertices of the section in the body frame (keel at the origin),
    /// counter-clockwise: the wedge's keel, knuckles and side tops, the
    /// outline's points; none for a circle.
    fn polygon(&self) -> Vec<[f64; 2]> {
        match self.shape {
            Shape::Wedge => {
                let (b, r, s) = (self.half_breadth(), self.knuckle_rise(), self.side_height);
                let mut p = vec![[0.0, 0.0], [b, r]];
                if s > 0.0 {
                    p.extend([[b, r + s], [-b, r + s]]);
                }
                p.push([-b, r]);
                p
            }
            Shape::Circle => vec![],
            Shape::Outline => {
                let twice: f64 = (0..self.points.len())
                    .map(|i| {
                        let (a, b) = (self.points[i], self.points[(i + 1) % self.points.len()]);
                        a[0] * b[1] - b[0] * a[1]
                    })
                    .sum();
                let mut p = self.points.clone();
                if twice < 0.0 {
                    p.reverse();
                }
                p
            }
        }
    }

    /// Half the section's width (m): the wedge's half-breadth, the radius,
    /// half the outline's extent in x.
    pub fn half_breadth(&self) -> f64 {
        match self.shape {
            Shape::Wedge => self.half_breadth.unwrap_or(0.0),
            Shape::Circle => self.radius.unwrap_or(0.0),
            Shape::Outline => {
                let [x0, x1] = self.x_extent();
                0.5 * (x1 - x0)
            }
        }
    }

    /// The section as placed at t = 0: `polygon` turned by the heel about
    /// the keel.
    fn placed_polygon(&self) -> Vec<[f64; 2]> {
        let (s, c) = self.heel_deg.to_radians().sin_cos();
        self.polygon()
            .into_iter()
            .map(|p| [c * p[0] - s * p[1], s * p[0] + c * p[1]])
            .collect()
    }

    /// Extent of the placed section along axis `k` (0: x, 1: y) relative to
    /// the keel (m).
    fn extent(&self, k: usize) -> [f64; 2] {
        if self.shape == Shape::Circle {
            let r = self.radius.unwrap_or(0.0);
            return if k == 0 { [-r, r] } else { [0.0, 2.0 * r] };
        }
        self.placed_polygon()
            .iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY], |e, p| {
                [e[0].min(p[k]), e[1].max(p[k])]
            })
    }

    /// The section's extent in x relative to the keel (m), heel included.
    pub fn x_extent(&self) -> [f64; 2] {
        self.extent(0)
    }

    /// The section's extent in y relative to the keel (m): lowest and highest
    /// point, heel included (an upright wedge and a circle start at the keel).
    pub fn y_extent(&self) -> [f64; 2] {
        self.extent(1)
    }

    /// Whether the section is its own mirror image in x = 0 (every vertex's
    /// mirror on the outline), as a symmetry plane through the keel needs.
    pub fn is_symmetric(&self) -> bool {
        if self.shape != Shape::Outline {
            return self.heel_deg == 0.0;
        }
        let p = self.polygon();
        let size = self.half_breadth().max(1e-12);
        let on = |q: [f64; 2]| {
            (0..p.len()).any(|i| {
                let (a, b) = (p[i], p[(i + 1) % p.len()]);
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let t = (((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / (dx * dx + dy * dy))
                    .clamp(0.0, 1.0);
                (q[0] - a[0] - t * dx).hypot(q[1] - a[1] - t * dy) < 1e-9 * size
            })
        };
        self.heel_deg == 0.0 && p.iter().all(|v| on([-v[0], v[1]]))
    }

    /// Half the width of the section's cut at `h` above its lowest point (m):
    /// the wetted half-width of von Karman's geometric estimate at penetration h.
    pub fn half_chord(&self, h: f64) -> f64 {
        if self.shape == Shape::Circle {
            let r = self.radius.unwrap_or(0.0);
            let h = h.clamp(0.0, r);
            return (2.0 * r * h - h * h).sqrt();
        }
        let y = self.y_extent()[0] + h;
        let p = self.placed_polygon();
        let mut e = [f64::INFINITY, f64::NEG_INFINITY];
        for i in 0..p.len() {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            if (a[1] - y) * (b[1] - y) <= 0.0 && a[1] != b[1] {
                let x = a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                e = [e[0].min(x), e[1].max(x)];
            }
        }
        if e[0] > e[1] {
            0.0
        } else {
            0.5 * (e[1] - e[0])
        }
    }

    /// The ratio of the wetted half-width's growth to the entry speed, dc/dh,
    /// that sizes the sound speed (`Case::max_speed`): kappa for an upright
    /// wedge; for other shapes, Wagner's pi/2 times the geometric mean slope
    /// c(h)/h of the faster-wetting side at a quarter of the half-breadth,
    /// which is kappa again for a wedge (of the flatter face, heeled) and 4.2
    /// for a circle, kept within [1, 10] (a flat bottom needs `fluid.c0`).
    pub fn speed_factor(&self) -> f64 {
        if self.shape == Shape::Wedge && self.heel_deg == 0.0 {
            return self.kappa();
        }
        // A cut within the section (a flat one may be lower than a quarter
        // of its breadth); a cut that misses it is a flat bottom: the cap.
        let [y0, y1] = self.y_extent();
        let h = (0.25 * self.half_breadth()).min(0.5 * (y1 - y0));
        let reach = self.reach(h);
        if h <= 0.0 || reach <= 0.0 {
            return 10.0;
        }
        (std::f64::consts::FRAC_PI_2 * reach / h).clamp(1.0, 10.0)
    }

    /// How far the section's cut at `h` above its lowest point reaches from
    /// the keel's vertical, the farther side (m): on a heeled body the side
    /// that wets faster.
    fn reach(&self, h: f64) -> f64 {
        if self.shape == Shape::Circle {
            return self.half_chord(h);
        }
        let y = self.y_extent()[0] + h;
        let p = self.placed_polygon();
        let mut far: f64 = 0.0;
        for i in 0..p.len() {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            if (a[1] - y) * (b[1] - y) <= 0.0 && a[1] != b[1] {
                let x = a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                far = far.max(x.abs());
            }
        }
        far
    }

    /// The largest downward entry speed of the motion (m/s); for a free body,
    /// the initial speed.
    pub fn entry_speed(&self) -> f64 {
        match self.motion {
            MotionKind::Constant => self.velocity.map_or(self.speed, |v| -v[1]),
            MotionKind::Free => self.speed,
            MotionKind::Table => self
                .velocity_table
                .iter()
                .map(|r| -r[2])
                .fold(0.0, f64::max),
        }
    }

    /// The largest speed of the motion, horizontal part and rotation included
    /// (m/s); for a free body, the initial speed.
    pub fn top_speed(&self) -> f64 {
        match self.motion {
            MotionKind::Constant => self.velocity.map_or(self.speed, |v| v[0].hypot(v[1])),
            MotionKind::Free => self.speed,
            MotionKind::Table => {
                // A body turning about its centre of mass: its surface moves at
                // up to |omega| times the farthest surface point's distance.
                let size = self.turning_radius();
                self.velocity_table
                    .iter()
                    .map(|r| r[1].hypot(r[2]) + r.get(3).map_or(0.0, |w| w.abs() * size))
                    .fold(0.0, f64::max)
            }
        }
    }

    /// Distance from the centre of mass to the farthest point of the surface
    /// (m): a vertex for a polygon (the farthest point of a polygon from any
    /// point is one of its vertices).
    pub fn turning_radius(&self) -> f64 {
        let c = self.centre_of_mass();
        let from_c = |p: [f64; 2]| (p[0] - c[0]).hypot(p[1] - c[1]);
        match self.shape {
            Shape::Circle => {
                let r = self.radius.unwrap_or(0.0);
                r + from_c([0.0, r])
            }
            _ => self.polygon().into_iter().map(from_c).fold(0.0, f64::max),
        }
    }

    /// Height of a wedge's knuckle above the keel (m).
    pub fn knuckle_rise(&self) -> f64 {
        self.half_breadth() * self.tan_beta()
    }

    /// Area of the whole section (m^2).
    pub fn section_area(&self) -> f64 {
        match self.shape {
            Shape::Circle => std::f64::consts::PI * self.radius.unwrap_or(0.0).powi(2),
            Shape::Wedge => {
                let (b, r) = (self.half_breadth(), self.knuckle_rise());
                b * r + 2.0 * b * self.side_height
            }
            Shape::Outline => {
                let p = self.polygon();
                0.5 * (0..p.len())
                    .map(|i| {
                        let (a, b) = (p[i], p[(i + 1) % p.len()]);
                        a[0] * b[1] - b[0] * a[1]
                    })
                    .sum::<f64>()
            }
        }
    }

    /// Centre of mass relative to the keel (m): given, or the section's
    /// centroid (uniformly filled).
    pub fn centre_of_mass(&self) -> [f64; 2] {
        if let Some(c) = self.centre_of_mass {
            return c;
        }
        match self.shape {
            Shape::Circle => [0.0, self.radius.unwrap_or(0.0)],
            Shape::Wedge => {
                // Triangle at 2/3 of the rise, the sides' rectangle at its middle.
                let (b, r, s) = (self.half_breadth(), self.knuckle_rise(), self.side_height);
                let (a_tri, a_side) = (b * r, 2.0 * b * s);
                let y = (a_tri * 2.0 * r / 3.0 + a_side * (r + 0.5 * s)) / (a_tri + a_side);
                [0.0, y]
            }
            Shape::Outline => {
                let p = self.polygon();
                let (mut cx, mut cy, mut twice) = (0.0, 0.0, 0.0);
                for i in 0..p.len() {
                    let (a, b) = (p[i], p[(i + 1) % p.len()]);
                    let w = a[0] * b[1] - b[0] * a[1];
                    cx += (a[0] + b[0]) * w;
                    cy += (a[1] + b[1]) * w;
                    twice += w;
                }
                [cx / (3.0 * twice), cy / (3.0 * twice)]
            }
        }
    }

    pub fn is_free(&self, d: Dof) -> bool {
        self.motion == MotionKind::Free && self.free.contains(&d)
    }

    /// Column `col` of the velocity table at time t (linear between rows,
    /// held beyond them) and its slope (piecewise constant, zero beyond);
    /// column 3, omega, is zero in a table of three columns.
    fn table_at(&self, t: f64, col: usize) -> (f64, f64) {
        let tab = &self.velocity_table;
        let v = |r: &Vec<f64>| r.get(col).copied().unwrap_or(0.0);
        let k = tab.partition_point(|r| r[0] <= t);
        if k == 0 {
            (v(&tab[0]), 0.0)
        } else if k == tab.len() {
            (v(&tab[k - 1]), 0.0)
        } else {
            let (a, b) = (&tab[k - 1], &tab[k]);
            let slope = (v(b) - v(a)) / (b[0] - a[0]);
            (v(a) + slope * (t - a[0]), slope)
        }
    }

    /// Velocity (vx, vy) at time t (for a free body: at t = 0).
    pub fn velocity(&self, t: f64) -> [f64; 2] {
        match self.motion {
            MotionKind::Constant => self.velocity.unwrap_or([0.0, -self.speed]),
            MotionKind::Free => [0.0, -self.speed],
            MotionKind::Table => [self.table_at(t, 1).0, self.table_at(t, 2).0],
        }
    }

    /// Acceleration at time t (piecewise constant for a table; for a free body,
    /// zero: its acceleration comes from the forces).
    pub fn acceleration(&self, t: f64) -> [f64; 2] {
        match self.motion {
            MotionKind::Constant | MotionKind::Free => [0.0, 0.0],
            MotionKind::Table => [self.table_at(t, 1).1, self.table_at(t, 2).1],
        }
    }

    /// Prescribed angular velocity (rad/s, anticlockwise) and acceleration at
    /// time t: a table's fourth column; zero otherwise.
    pub fn rotation(&self, t: f64) -> (f64, f64) {
        match self.motion {
            MotionKind::Table => self.table_at(t, 3),
            _ => (0.0, 0.0),
        }
    }

    /// Whether a table turns the body.
    pub fn turns(&self) -> bool {
        self.motion == MotionKind::Table
            && self
                .velocity_table
                .iter()
                .any(|r| r.get(3).is_some_and(|w| *w != 0.0))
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
        let c_end = body.wetted_fraction * body.half_breadth();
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
            let [y0, y1] = body.y_extent();
            let above = y1 - y0 + body.half_breadth();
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
            // The lowest point of the section on the surface, mid-tank.
            b.keel = Some([0.5 * tank.width, top - body.y_extent()[0]]);
        }
        if self.time.end.is_none() {
            if body.motion != MotionKind::Constant {
                return Err(CaseError::new(
                    "time.end",
                    "is needed unless the body moves at constant speed",
                ));
            }
            // Wagner on a wedge: c = kappa V t, so c_end is wetted at
            // t = c_end / (kappa V); a circle: when its geometric wetted
            // half-width, sqrt(2 R h - h^2), reaches c_end.
            self.time.end = Some(match body.shape {
                Shape::Wedge => c_end / (body.kappa() * body.entry_speed()),
                Shape::Circle => {
                    let r = body.half_breadth();
                    (r - (r * r - c_end * c_end).sqrt()) / body.entry_speed()
                }
                Shape::Outline => {
                    return Err(CaseError::new(
                        "time.end",
                        "is needed for an outline body (no wetting law gives its end)",
                    ))
                }
            });
        }
        Ok(())
    }

    /// The body against the symmetry plane, the tank and the spacing.
    pub(super) fn validate_body(&self, tank: &Tank) -> Result<(), CaseError> {
        let dx = self.resolution.dx;
        if let Some(b) = &self.body {
            check_body(b)?;
            if self.symmetry.enabled && b.gauges.iter().any(|&g| g < 0.0) {
                return Err(CaseError::new(
                    "body.gauges",
                    "a negative position lies on the left half, which the symmetry plane \
                     leaves out; give its mirror image (the same distance, positive)",
                ));
            }
            if b.shape == Shape::Outline {
                let o = b.outline_shape(dx)?;
                thick_enough(&o, dx, self.body_layers())?;
            }
            if self.symmetry.enabled && !b.is_symmetric() {
                let key = if b.heel_deg != 0.0 {
                    "body.heel_deg"
                } else {
                    "body.points"
                };
                return Err(CaseError::new(
                    key,
                    "the section (heel included) is not its own mirror image in the keel's \
                     vertical, which a symmetry plane needs; disable [symmetry]",
                ));
            }
            let e = b.external_force;
            let sideways = b.is_free(Dof::X)
                || b.is_free(Dof::Rotation)
                || e[0] != 0.0
                || e[2] != 0.0
                || b.velocity.is_some_and(|v| v[0] != 0.0)
                || (b.motion == MotionKind::Table && b.velocity_table.iter().any(|r| r[1] != 0.0))
                || b.turns();
            if self.symmetry.enabled && sideways {
                return Err(CaseError::new(
                    "body.free",
                    "with a symmetry plane the body can only move in y (and take no \
                     sideways force or moment); disable [symmetry] for x or rotation, \
                     an oblique entry or a table with vx or omega",
                ));
            }
            let [kx, ky] = b.keel.unwrap_or([0.5 * tank.width, 0.0]);
            finite("body.keel", &[kx, ky])?;
            let skin = b.layers.unwrap_or(3) as f64 * dx;
            let [x0, x1] = b.x_extent();
            if kx + x0 - skin < 0.0 || kx + x1 + skin > tank.width || ky < 0.0 || ky > tank.height {
                return Err(CaseError::new(
                    "body.keel",
                    format!(
                        "the body (keel at ({kx}, {ky}), reaching {x0} to {x1} m from it in x) does \
                         not fit in the tank [0, {}] x [0, {}]",
                        tank.width, tank.height
                    ),
                ));
            }
            if b.half_breadth() < 4.0 * dx {
                let key = match b.shape {
                    Shape::Wedge => "body.half_breadth",
                    Shape::Circle => "body.radius",
                    Shape::Outline => "body.outline",
                };
                return Err(CaseError::new(
                    key,
                    format!(
                        "the body's half-width {} m is under 4 particle spacings (dx = {dx})",
                        b.half_breadth()
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// An outline must carry its particle layers: every face a particle within
/// dx of its middle (a section thinner than about dx gets none, and the water
/// it displaces would leave a hole with no wall).
fn thick_enough(o: &crate::outline::Outline, dx: f64, layers: usize) -> Result<(), CaseError> {
    let surface = crate::body::Surface::polygon(&o.points);
    let pts = surface.particles(dx, layers);
    for (a, b, _) in o.edges() {
        let m = (a + b) * 0.5;
        if !pts.iter().any(|p| (p - m).norm() < dx) {
            return Err(CaseError::new(
                "body.outline",
                format!(
                    "the section is too thin to carry its particle layers at ({:.4}, {:.4}): \
                     no particle within dx = {dx} of that face's middle",
                    m.x, m.y
                ),
            ));
        }
    }
    Ok(())
}

/// The keys of one shape, refused on the others.
fn check_shape(b: &Body) -> Result<(), CaseError> {
    let shape = b.shape.name();
    let foreign = |key: &str, belongs: &str| {
        Err(CaseError::new(
            format!("body.{key}"),
            format!("belongs to shape = \"{belongs}\", not \"{shape}\""),
        ))
    };
    let wedge = b.shape == Shape::Wedge;
    if !wedge && b.deadrise_deg.is_some() {
        return foreign("deadrise_deg", "wedge");
    }
    if !wedge && b.half_breadth.is_some() {
        return foreign("half_breadth", "wedge");
    }
    if !wedge && b.side_height != 0.0 {
        return foreign("side_height", "wedge");
    }
    if b.shape != Shape::Circle && b.radius.is_some() {
        return foreign("radius", "circle");
    }
    if b.shape != Shape::Outline && (b.outline.is_some() || !b.points.is_empty()) {
        let key = if b.outline.is_some() {
            "outline"
        } else {
            "points"
        };
        return foreign(key, "outline");
    }
    let missing = |key: &str, what: &str| {
        Err(CaseError::new(
            format!("body.{key}"),
            format!("is needed for shape = \"{shape}\" ({what})"),
        ))
    };
    match b.shape {
        Shape::Wedge => {
            let Some(beta) = b.deadrise_deg else {
                return missing("deadrise_deg", "degrees");
            };
            if !(beta.is_finite() && beta > 0.0 && beta < 90.0) {
                return Err(CaseError::new(
                    "body.deadrise_deg",
                    format!("must lie strictly between 0 and 90 degrees, got {beta}"),
                ));
            }
            match b.half_breadth {
                Some(h) => positive("body.half_breadth", h)?,
                None => return missing("half_breadth", "m"),
            }
            non_negative("body.side_height", b.side_height)?;
        }
        Shape::Circle => match b.radius {
            Some(r) => positive("body.radius", r)?,
            None => return missing("radius", "m"),
        },
        Shape::Outline => {
            if b.points.len() < 3 {
                return Err(CaseError::new(
                    "body.outline",
                    format!(
                        "is needed for shape = \"outline\": a CSV file of the section's x, y \
                         (or body.points; {} points given)",
                        b.points.len()
                    ),
                ));
            }
            for (k, p) in b.points.iter().enumerate() {
                finite(&format!("body.points[{k}]"), p)?;
            }
        }
    }
    Ok(())
}

/// Length of the surface (m).
fn perimeter(b: &Body) -> f64 {
    match b.shape {
        Shape::Circle => 2.0 * std::f64::consts::PI * b.half_breadth(),
        _ => {
            let p = b.polygon();
            (0..p.len())
                .map(|i| {
                    let (a, c) = (p[i], p[(i + 1) % p.len()]);
                    (a[0] - c[0]).hypot(a[1] - c[1])
                })
                .sum()
        }
    }
}

fn check_body(b: &Body) -> Result<(), CaseError> {
    check_shape(b)?;
    if b.shape == Shape::Circle && b.heel_deg != 0.0 {
        return Err(CaseError::new(
            "body.heel_deg",
            "a circle has no heel (turning it about its lowest point only moves it)",
        ));
    }
    if !(b.heel_deg.is_finite() && b.heel_deg.abs() < 90.0) {
        return Err(CaseError::new(
            "body.heel_deg",
            format!(
                "must lie strictly between -90 and 90 degrees, got {}",
                b.heel_deg
            ),
        ));
    }
    if let Some(v) = b.velocity {
        finite("body.velocity", &v)?;
        if b.motion != MotionKind::Constant {
            return Err(CaseError::new(
                "body.velocity",
                "is for motion = \"constant\" (a table gives vx and vy per row)",
            ));
        }
        if b.speed != 0.0 {
            return Err(CaseError::new(
                "body.velocity",
                "give body.speed (straight down) or body.velocity, not both",
            ));
        }
        if v[1] >= 0.0 {
            return Err(CaseError::new(
                "body.velocity",
                format!("must move the body down into the water (vy < 0), got {v:?}"),
            ));
        }
    }
    if !(0.0..=2.0).contains(&b.probe_offset) {
        return Err(CaseError::new(
            "body.probe_offset",
            format!("must lie in [0, 2] spacings, got {}", b.probe_offset),
        ));
    }
    // A wedge's gauges lie on a face or side; other shapes' anywhere on the
    // surface, up to half its length either way from the keel.
    let (reach, along) = match b.shape {
        Shape::Wedge => (
            b.half_breadth() / b.deadrise().to_radians().cos() + b.side_height,
            "each half (face and side)",
        ),
        _ => (0.5 * perimeter(b), "the surface either way"),
    };
    for (k, &g) in b.gauges.iter().enumerate() {
        if !(g.is_finite() && g.abs() <= reach) {
            return Err(CaseError::new(
                "body.gauges",
                format!(
                    "gauge {k} at {g} m is off the surface, which reaches {reach:.4} m \
                     from the keel along {along}"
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
        MotionKind::Constant if b.velocity.is_none() => positive("body.speed", b.speed)?,
        MotionKind::Constant => {}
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
            let cols = b.velocity_table[0].len();
            for (i, r) in b.velocity_table.iter().enumerate() {
                if !(r.len() == 3 || r.len() == 4) || r.len() != cols {
                    return Err(CaseError::new(
                        format!("body.velocity_table[{i}]"),
                        format!(
                            "has {} values; every row is [t, vx, vy] or every row [t, vx, vy, omega]",
                            r.len()
                        ),
                    ));
                }
                finite(&format!("body.velocity_table[{i}]"), r)?;
                if i > 0 && r[0] <= b.velocity_table[i - 1][0] {
                    return Err(CaseError::new(
                        format!("body.velocity_table[{i}]"),
                        "times must increase",
                    ));
                }
            }
            if b.entry_speed() <= 0.0 && !b.turns() {
                return Err(CaseError::new(
                    "body.velocity_table",
                    "neither moves the body down nor turns it",
                ));
            }
        }
    }
    Ok(())
}
