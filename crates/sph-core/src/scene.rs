//! Building the particles of a scene from its case: tank walls and water blocks.

use crate::config::{Case, Side};
use crate::particles::{Kind, Particles, Vec2};

/// Place `n` points evenly in [a, b] at cell centres: a + (i + 1/2)(b - a)/n.
fn lattice(a: f64, b: f64, dx: f64) -> impl Iterator<Item = f64> {
    let n = ((b - a) / dx).round().max(1.0) as usize;
    let s = (b - a) / n as f64;
    (0..n).map(move |i| a + (i as f64 + 0.5) * s)
}

/// Fluid blocks on a lattice, in hydrostatic equilibrium under their own top
/// surface, then several layers of wall particles outside the tank's inner faces.
pub fn build_particles(case: &Case) -> Particles {
    let dx = case.resolution.dx;
    let body = case
        .body
        .as_ref()
        .map(|b| crate::body::RigidBody::new(b, dx, case.body_layers(), false));
    let mut parts = Builder {
        parts: Particles::default(),
        body: body.as_ref(),
        margin: 0.5 * dx,
        plane: case.symmetry_plane(),
        tol: 1e-9 * dx,
        levels: crate::levels::Levels::of(case),
    };
    let prm = crate::params::Params::from_case(case);
    let eos = prm.eos;
    let g_down = (-case.physics.gravity[1]).max(0.0);
    if case.has_levels() {
        build_levels(case, &prm, &mut parts);
        push_body(case, body.as_ref(), &mut parts);
        return parts.parts;
    }
    let layer = case.air_layer();
    // The weight of the air layer on the water below it.
    let air_over = |x: f64| match (layer, &prm.air) {
        (Some(b), Some(a)) if x >= b[0] && x < b[1] => a.eos.rho0 * g_down * (b[3] - b[2]),
        _ => 0.0,
    };

    for w in &case.water {
        let nx = ((w.x[1] - w.x[0]) / dx).round().max(1.0);
        let ny = ((w.y[1] - w.y[0]) / dx).round().max(1.0);
        let cell_area = (w.x[1] - w.x[0]) / nx * (w.y[1] - w.y[0]) / ny;
        let vel = Vec2::new(w.velocity[0], w.velocity[1]);
        let topmost = w.y[1] >= case.water_top();
        for y in lattice(w.y[0], w.y[1], dx) {
            // Hydrostatic pressure below the block's top (plus any pulse), and the
            // Tait density for it.
            let p_h = eos.rho0 * g_down * (w.y[1] - y);
            for x in lattice(w.x[0], w.x[1], dx) {
                let at = Vec2::new(x, y);
                let p_h = if topmost { p_h + air_over(x) } else { p_h };
                if let (true, Some(a)) = (case.in_air([x, y]), &prm.air) {
                    // Air carved out of the water (a bubble): at rest under its
                    // own weight, at the water's pressure at the region's
                    // middle plus the capillary jump sigma / R of a circle. (The
                    // water's pressure at each point would give the air a
                    // gradient rho_w g, a thousand times its weight.)
                    let r = case
                        .air
                        .as_ref()
                        .and_then(|c| c.region.iter().find(|r| r.contains([x, y])));
                    let p_air = match r {
                        Some(r) => {
                            let b = r.bounds();
                            let mid = 0.5 * (b[2] + b[3]);
                            let p_mid = eos.rho0 * g_down * (w.y[1] - mid)
                                + if topmost { air_over(x) } else { 0.0 };
                            let laplace = r.radius.map_or(0.0, |rad| a.sigma / rad);
                            p_mid + laplace + a.eos.rho0 * g_down * (mid - y)
                        }
                        None => p_h,
                    };
                    let rho = a.initial_density(p_air);
                    parts.push(Kind::Air, at, vel, rho, rho * cell_area);
                    continue;
                }
                let (dp, du) = case
                    .pulse
                    .as_ref()
                    .map_or((0.0, Vec2::zeros()), |p| pulse(p, &at, &eos));
                let rho = eos.density(p_h + dp);
                parts.push(Kind::Fluid, at, vel + du, rho, rho * cell_area);
            }
        }
    }
    if let Some(a) = &prm.air {
        build_air(case, a, &mut parts);
    }

    let tank = case.tank();
    let (wid, hei) = (tank.width, tank.height);
    let nl = case.wall_layers();
    let thick = nl as f64 * dx;
    let has = |s: Side| tank.walls.contains(&s);
    let (left, right) = (has(Side::Left), has(Side::Right));
    // Bottom and top rows reach under the side walls so that corners are filled.
    let x0 = if left { -thick } else { 0.0 };
    let x1 = if right { wid + thick } else { wid };
    let wall_mass = eos.rho0 * dx * dx;
    let mut wall = |p: Vec2| {
        parts.push(Kind::Wall, p, Vec2::zeros(), eos.rho0, wall_mass);
    };
    for k in 0..nl {
        let off = (k as f64 + 0.5) * dx;
        if has(Side::Bottom) {
            lattice(x0, x1, dx).for_each(|x| wall(Vec2::new(x, -off)));
        }
        if has(Side::Top) {
            lattice(x0, x1, dx).for_each(|x| wall(Vec2::new(x, hei + off)));
        }
        for y in lattice(0.0, hei, dx) {
            if left {
                wall(Vec2::new(-off, y));
            }
            if right {
                wall(Vec2::new(wid + off, y));
            }
        }
    }
    push_body(case, body.as_ref(), &mut parts);
    parts.parts
}

/// The body's particles, of the finest level where the run has levels.
fn push_body(case: &Case, body: Option<&crate::body::RigidBody>, parts: &mut Builder) {
    let Some(body) = body else {
        return;
    };
    let dx = case.resolution.dx;
    let rho0 = case.fluid.rho0;
    for p in body.particles(dx, case.body_layers()) {
        let x = body.keel + crate::body::rotate(p, body.theta);
        let v = body.kin.velocity_at(&x);
        if case.has_levels() {
            parts.push_level(0, Kind::Body, x, v, rho0, rho0 * dx * dx);
        } else {
            parts.push(Kind::Body, x, v, rho0, rho0 * dx * dx);
        }
    }
}

/// Collects a scene's particles, dropping as it goes those the scene does not
/// keep: water within half a spacing of the body, and in a symmetric scene the
/// side x < x0 of the plane (a particle on the plane is its own image, so it
/// keeps half its mass: it and its image make one particle). Building the
/// whole scene and cutting it afterwards peaked at 280 bytes per particle for
/// the 4.5e6-particle half wedge scene, twice its particles held at once.
struct Builder<'a> {
    parts: Particles,
    body: Option<&'a crate::body::RigidBody>,
    margin: f64,
    plane: Option<f64>,
    tol: f64,
    /// The resolution levels, which give each particle its smoothing length.
    levels: Option<crate::levels::Levels>,
}

impl Builder<'_> {
    /// Keep the particle unless the scene drops it; whether it was kept.
    fn push(&mut self, kind: Kind, pos: Vec2, vel: Vec2, rho: f64, mass: f64) -> bool {
        if let (true, Some(b)) = (kind.is_fluid(), self.body) {
            if b.height_above_surface(&pos) < self.margin {
                return false;
            }
        }
        let mass = match self.plane {
            Some(x0) if pos.x < x0 - self.tol => return false,
            Some(x0) if pos.x <= x0 + self.tol => 0.5 * mass,
            _ => mass,
        };
        self.parts.push(kind, pos, vel, rho, mass);
        true
    }

    /// [`Self::push`] of a particle of resolution level `level`.
    #[allow(clippy::too_many_arguments)]
    fn push_level(&mut self, level: u8, kind: Kind, pos: Vec2, vel: Vec2, rho: f64, mass: f64) {
        if self.push(kind, pos, vel, rho, mass) {
            let lv = self.levels.as_ref().expect("a scene with levels");
            self.parts.level.push(level);
            self.parts.hsml.push(lv.smoothing(level, &pos));
        }
    }
}

/// The cells of a quadtree over the box [x0, x1] x [y0, y1] of `n` = (nx,
/// ny) cells of the finest level (side s = the span over n, the uniform
/// lattice's): a cell of level l groups 2^l x 2^l of them, from the box's
/// lower corner, and is split into four while the case wants a finer level
/// at its centre (`Levels::level_at`) or it does not fit in the box (the last
/// rows and columns, where the box is not a whole number of coarse cells).
/// So the levels tile the box with neither gaps nor overlaps, each zone
/// snapped to the cells of its level. Calls `f(level, centre, (sx, sy))`
/// for each leaf, with its sides.
fn quadtree(
    lv: &crate::levels::Levels,
    [x0, x1, y0, y1]: [f64; 4],
    (nx, ny): (usize, usize),
    top: u8,
    f: &mut impl FnMut(u8, Vec2, (f64, f64)),
) {
    let (sx, sy) = ((x1 - x0) / nx as f64, (y1 - y0) / ny as f64);
    let mut stack = Vec::new();
    let g = 1usize << top;
    for j in (0..ny).step_by(g) {
        for i in (0..nx).step_by(g) {
            stack.push((i, j, top));
        }
    }
    // Depth first, each cell's children in order: the same particles in the
    // same order on every build.
    stack.reverse();
    while let Some((i, j, l)) = stack.pop() {
        let w = 1usize << l;
        let fits = i + w <= nx && j + w <= ny;
        let (cx, cy) = (
            x0 + (i as f64 + 0.5 * w as f64) * sx,
            y0 + (j as f64 + 0.5 * w as f64) * sy,
        );
        if l == 0 || (fits && lv.level_at(&Vec2::new(cx, cy)) >= l) {
            let side = (w as f64 * sx, w as f64 * sy);
            f(l, Vec2::new(cx, cy), side);
            continue;
        }
        let h = w / 2;
        for (di, dj) in [(h, h), (0, h), (h, 0), (0, 0)] {
            if i + di < nx && j + dj < ny {
                stack.push((i + di, j + dj, l - 1));
            }
        }
    }
}

/// A variable-resolution scene (`levels.rs`): each water block tiled by the
/// quadtree of its levels, a particle of level l holding the area of its
/// cell (spacing 2^l dx); the walls, along each face, by the same tree in
/// one dimension, `wall_layers` layers of their segment's level thick, the
/// level that of the water just inside the face. The body's particles are
/// of the finest level.
fn build_levels(case: &Case, prm: &crate::params::Params, parts: &mut Builder) {
    let eos = prm.eos;
    let top = case.resolution.levels - 1;
    let dx = case.resolution.dx;
    let g_down = (-case.physics.gravity[1]).max(0.0);
    let cells = |a: f64, b: f64| ((b - a) / dx).round().max(1.0) as usize;
    let lv = crate::levels::Levels::of(case).expect("a case with levels");
    for w in &case.water {
        let vel = Vec2::new(w.velocity[0], w.velocity[1]);
        let n = (cells(w.x[0], w.x[1]), cells(w.y[0], w.y[1]));
        let bounds = [w.x[0], w.x[1], w.y[0], w.y[1]];
        quadtree(&lv, bounds, n, top, &mut |l, at, (sx, sy)| {
            let p_h = eos.rho0 * g_down * (w.y[1] - at.y);
            let (dp, du) = case
                .pulse
                .as_ref()
                .map_or((0.0, Vec2::zeros()), |p| pulse(p, &at, &eos));
            let rho = eos.density(p_h + dp);
            parts.push_level(l, Kind::Fluid, at, vel + du, rho, rho * sx * sy);
        });
    }
    let tank = case.tank();
    let (wid, hei) = (tank.width, tank.height);
    let nl = case.wall_layers();
    let has = |s: Side| tank.walls.contains(&s);
    let mut wall = |l: u8, p: Vec2, s: f64| {
        parts.push_level(l, Kind::Wall, p, Vec2::zeros(), eos.rho0, eos.rho0 * s * s)
    };
    // A face of length `len` from `foot(0)`, with `inward` its unit normal
    // into the tank: segments of 2^l finest ones, split while the water just
    // inside wants a finer level or the segment does not fit.
    let mut face = |len: f64, foot: &dyn Fn(f64) -> Vec2, inward: Vec2| {
        let n = cells(0.0, len);
        let s0 = len / n as f64;
        let g = 1usize << top;
        let mut stack: Vec<(usize, u8)> = (0..n).step_by(g).rev().map(|i| (i, top)).collect();
        while let Some((i, l)) = stack.pop() {
            let w = 1usize << l;
            let (t, s) = ((i as f64 + 0.5 * w as f64) * s0, w as f64 * s0);
            let inside = foot(t) + inward * (0.25 * s);
            if l == 0 || (i + w <= n && lv.level_at(&inside) >= l) {
                for k in 0..nl {
                    wall(l, foot(t) - inward * ((k as f64 + 0.5) * s), s);
                }
                continue;
            }
            let h = w / 2;
            if i + h < n {
                stack.push((i + h, l - 1));
            }
            stack.push((i, l - 1));
        }
    };
    if has(Side::Bottom) {
        face(wid, &|t| Vec2::new(t, 0.0), Vec2::new(0.0, 1.0));
    }
    if has(Side::Top) {
        face(wid, &|t| Vec2::new(t, hei), Vec2::new(0.0, -1.0));
    }
    if has(Side::Left) {
        face(hei, &|t| Vec2::new(0.0, t), Vec2::new(1.0, 0.0));
    }
    if has(Side::Right) {
        face(hei, &|t| Vec2::new(wid, t), Vec2::new(-1.0, 0.0));
    }
    // The corners where two walls meet: a block of nl x nl particles of the
    // level of the water in the corner.
    for (sx, sy, x, y) in [
        (Side::Left, Side::Bottom, 0.0, 0.0),
        (Side::Right, Side::Bottom, wid, 0.0),
        (Side::Left, Side::Top, 0.0, hei),
        (Side::Right, Side::Top, wid, hei),
    ] {
        if !(has(sx) && has(sy)) {
            continue;
        }
        let out = Vec2::new(
            if x > 0.0 { 1.0 } else { -1.0 },
            if y > 0.0 { 1.0 } else { -1.0 },
        );
        let inside = Vec2::new(x, y) - out * (1e-9 * dx);
        let l = lv.level_at(&inside);
        let s = dx * f64::from(1u32 << l);
        for i in 0..nl {
            for j in 0..nl {
                let off = Vec2::new(out.x * (i as f64 + 0.5) * s, out.y * (j as f64 + 0.5) * s);
                wall(l, Vec2::new(x, y) + off, s);
            }
        }
    }
}

/// The air outside the water: the layer on the water, at the hydrostatic
/// pressure of the air above (zero at its top), and the regions that do not
/// lie in water (regions in water were carved out of it above).
fn build_air(case: &Case, a: &crate::params::AirPhase, parts: &mut Builder) {
    let dx = case.resolution.dx;
    let g_down = (-case.physics.gravity[1]).max(0.0);
    let in_water = |x: f64, y: f64| {
        case.water
            .iter()
            .any(|w| x >= w.x[0] && x < w.x[1] && y >= w.y[0] && y < w.y[1])
    };
    let mut boxes: Vec<([f64; 4], Option<usize>)> = Vec::new();
    if let Some(b) = case.air_layer() {
        boxes.push((b, None));
    }
    let regions = &case.air.as_ref().expect("two-phase").region;
    boxes.extend(
        regions
            .iter()
            .enumerate()
            .map(|(i, r)| (r.bounds(), Some(i))),
    );
    let layer = case.air_layer();
    for (b, region) in boxes {
        let nx = ((b[1] - b[0]) / dx).round().max(1.0);
        let ny = ((b[3] - b[2]) / dx).round().max(1.0);
        let cell_area = (b[1] - b[0]) / nx * (b[3] - b[2]) / ny;
        for y in lattice(b[2], b[3], dx) {
            for x in lattice(b[0], b[1], dx) {
                if let Some(i) = region {
                    let in_layer =
                        layer.is_some_and(|l| x >= l[0] && x < l[1] && y >= l[2] && y < l[3]);
                    let earlier = regions[..i].iter().any(|r| r.contains([x, y]));
                    if !regions[i].contains([x, y]) || in_layer || earlier || in_water(x, y) {
                        continue;
                    }
                }
                // The air's own law even where sealed air takes the gas law: its
                // weight is a few pascals, where the two agree.
                let rho = a.eos.density(a.eos.rho0 * g_down * (b[3] - y));
                parts.push(
                    Kind::Air,
                    Vec2::new(x, y),
                    Vec2::zeros(),
                    rho,
                    rho * cell_area,
                );
            }
        }
    }
}

/// Bytes held per particle by the solver, for memory estimates:
/// the state and derivatives (position, velocity, acceleration, XSPH: 4 x 16;
/// density, mass, its rate: 3 x 8; kind 1, id 4), the reorder's scratch (29),
/// the pressure and 1 / rho (16), the wall states (40) and ghost velocities (16), and the
/// neighbour search (sort key 8, cell 4, order 4, cell starts about 8 for
/// two cells per particle). `Simulation::heap_bytes` measures it: 214 for the
/// wedge, 224 for the dam break's mostly empty tank. [`bytes_per_particle`]
/// adds what a case switches on.
pub const BYTES_PER_PARTICLE: usize = 4 * 16 + 3 * 8 + 1 + 4 + 29 + 16 + 40 + 16 + 8 + 4 + 4 + 8;

/// Bytes per particle for this case: the base, plus the running mean of zones
/// that relax to it (16), the Verlet scheme's second chain (v and rho: 24)
/// or the fused symplectic scheme's older rates and step arrays (48).
pub fn bytes_per_particle(case: &Case) -> usize {
    use crate::config::{RelaxTo, Scheme};
    let mean = case.damping.iter().any(|z| z.relax_to == RelaxTo::Mean);
    let verlet = case.time.scheme == Scheme::Verlet;
    // The fused symplectic scheme's rates one step back (a and D: 24) and
    // its predicted velocity and rho^n within a step (24).
    let fused = case.time.scheme == Scheme::SymplecticFused;
    // Sealed air's law: each particle's rho_atm, its cavity's p_c and mean
    // density (`cavities.rs`; the cut's own arrays are per air particle).
    let adiabatic = case
        .air
        .as_ref()
        .is_some_and(|a| a.enabled && a.cavities == crate::config::CavityLaw::Adiabatic);
    BYTES_PER_PARTICLE
        + if mean { 16 } else { 0 }
        + if verlet { 24 } else { 0 }
        + if fused { 48 } else { 0 }
        + if adiabatic { 24 } else { 0 }
}

/// Pressure and velocity perturbation of an initial Gaussian pulse at a point.
fn pulse(p: &crate::config::Pulse, at: &Vec2, eos: &crate::eos::Tait) -> (f64, Vec2) {
    use crate::config::PulseShape;
    let c = Vec2::new(p.center[0], p.center[1]);
    match p.shape {
        PulseShape::Plane => {
            let n = Vec2::new(p.direction[0], p.direction[1]).normalize();
            let s = (at - c).dot(&n) / p.width;
            let dp = p.amplitude * (-s * s).exp();
            // A simple wave travelling along n: u' = p' / (rho0 c0).
            (dp, n * (dp / (eos.rho0 * eos.c0)))
        }
        PulseShape::Cylinder => {
            let s = (at - c).norm() / p.width;
            (p.amplitude * (-s * s).exp(), Vec2::zeros())
        }
    }
}

#[cfg(test)]
mod tests {
    /// The estimate `sph check` prints agrees with what a built scene holds.
    #[test]
    fn memory_estimate_matches_the_solver() {
        let text = include_str!("../../../cases/dam_break.toml");
        for scheme in [
            crate::config::Scheme::Symplectic,
            crate::config::Scheme::Verlet,
            crate::config::Scheme::SymplecticFused,
        ] {
            let mut case: crate::Case = toml::from_str(text).unwrap();
            case.resolution.dx = 0.02;
            case.time.scheme = scheme;
            let sim = crate::Simulation::new(&case).unwrap();
            let per = sim.heap_bytes() as f64 / sim.particles.len() as f64;
            let est = super::bytes_per_particle(&case) as f64;
            assert!(
                (per / est - 1.0).abs() < 0.1,
                "{scheme:?}: measured {per:.0} B, estimate {est} B"
            );
        }
        // Sealed air's law adds its arrays (cases/gas_cylinder.toml).
        let text = include_str!("../../../cases/gas_cylinder.toml");
        let case: crate::Case = toml::from_str(text).unwrap();
        let sim = crate::Simulation::new(&case).unwrap();
        let per = sim.heap_bytes() as f64 / sim.particles.len() as f64;
        let est = super::bytes_per_particle(&case) as f64;
        assert!(
            (per / est - 1.0).abs() < 0.1,
            "adiabatic air: measured {per:.0} B, estimate {est} B"
        );
    }
}
