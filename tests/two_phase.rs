//! Two-phase air-water runs: the still interface (cases/air_water_tank.toml).

// Particle loops index several arrays by particle.
#![allow(clippy::needless_range_loop)]

mod common;

use sph_core::{Kind, Simulation, Vec2};

/// Heights of the interface, the 0.5 contour of the water fraction
/// C = sum_water W V / sum_fluid W V (the Shepard interpolation of the colour
/// 1 in water, 0 in air, by `postprocess::interpolate`), above each station x,
/// searched on a grid of spacing dx/50 in [lo, hi] and interpolated linearly
/// between its points.
fn interface_heights(sim: &Simulation, stations: &[f64], lo: f64, hi: f64) -> Vec<f64> {
    use sph_core::postprocess::{interpolate, Interp};
    let pt = &sim.particles;
    let fluid: Vec<usize> = (0..pt.len()).filter(|&i| pt.kind[i].is_fluid()).collect();
    let pos: Vec<Vec2> = fluid.iter().map(|&i| pt.pos[i]).collect();
    let vol: Vec<f64> = fluid.iter().map(|&i| pt.mass[i] / pt.rho[i]).collect();
    let colour: Vec<f64> = fluid
        .iter()
        .map(|&i| if pt.kind[i] == Kind::Fluid { 1.0 } else { 0.0 })
        .collect();
    let n = ((hi - lo) / (sim.params.dx / 50.0)).round() as usize;
    let ys: Vec<f64> = (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect();
    let points: Vec<Vec2> = stations
        .iter()
        .flat_map(|&x| ys.iter().map(move |&y| Vec2::new(x, y)))
        .collect();
    let c = interpolate(
        &sim.params.kernel,
        &pos,
        &vol,
        &colour,
        &points,
        Interp::Shepard,
    );
    c.chunks(ys.len())
        .map(|col| {
            let k = (0..n)
                .find(|&k| col[k].0 >= 0.5 && col[k + 1].0 < 0.5)
                .expect("the interface lies in the search window");
            let (c0, c1) = (col[k].0, col[k + 1].0);
            ys[k] + (c0 - 0.5) / (c0 - c1) * (ys[k + 1] - ys[k])
        })
        .collect()
}

/// Still air (1.204 kg/m^3) over still water, 2 s at dx = 1 cm (25 spacings of
/// each). Checks, sampled every 0.01 s (the interface's shape every 0.05 s):
/// - the interface (the 0.5 contour of the colour function, at stations 2h
///   clear of the walls) stays flat: its vertical spread is within 0.5 dx;
/// - no particle changes side: every water particle stays below the initial
///   interface and every air particle above it;
/// - the pressure is continuous across the interface: the water's and the air's
///   pressures, each carried hydrostatically from its particles next to the
///   interface to the interface, agree on average over t in [0.5, 2] s within
///   0.25 rho_w g dx. (The water's own acoustic noise there is about
///   0.5 rho_w g dx. Measured: 0.17 rho_w g dx, nearly all of it the surface
///   row's own excess pressure, which a single-phase free surface shows as
///   well: 0.16 rho_w g dx in the same tank without air.)
#[test]
fn still_air_over_still_water_keeps_a_flat_sharp_interface() {
    let case = common::load("air_water_tank.toml", &[]);
    let mut sim = Simulation::new(&case).unwrap();
    let dx = case.resolution.dx;
    let h = sim.params.h;
    let g = 9.81;
    let (rho_w, rho_a) = (case.fluid.rho0, case.air.as_ref().unwrap().rho0);
    let y0 = case.water_top();
    let width = case.tank().width;
    let stations: Vec<f64> = (0..)
        .map(|i| 2.0 * h + i as f64 * 0.5 * dx)
        .take_while(|&x| x <= width - 2.0 * h)
        .collect();
    let (mut worst_spread, mut worst_particle_spread) = (0.0f64, 0.0f64);
    let mut jumps = Vec::new();
    let mut next = 0.0;
    while sim.time < 2.0 {
        sim.step().unwrap();
        if sim.time < next {
            continue;
        }
        // The pressure every 0.01 s (the column's acoustic period 4 H / c0 is
        // 0.045 s: sampling every 0.05 s would see it stroboscopically), the
        // interface's shape every 0.05 s.
        next += 0.01;
        if (sim.time / 0.05).round() as i64 != ((sim.time - 0.01) / 0.05).round() as i64 {
            let hs = interface_heights(&sim, &stations, y0 - 5.0 * dx, y0 + 5.0 * dx);
            let spread = hs.iter().cloned().fold(f64::MIN, f64::max)
                - hs.iter().cloned().fold(f64::MAX, f64::min);
            worst_spread = worst_spread.max(spread);
        }

        let pt = &sim.particles;
        let (water, air): (Vec<usize>, Vec<usize>) = (0..pt.len())
            .filter(|&i| pt.kind[i].is_fluid())
            .partition(|&i| pt.kind[i] == Kind::Fluid);
        for &i in &water {
            assert!(
                pt.pos[i].y < y0,
                "t = {:.3}: water particle {} at {:?} is above the interface",
                sim.time,
                pt.id[i],
                pt.pos[i]
            );
        }
        for &i in &air {
            assert!(
                pt.pos[i].y > y0,
                "t = {:.3}: air particle {} at {:?} is below the interface",
                sim.time,
                pt.id[i],
                pt.pos[i]
            );
        }
        // Particles next to the other phase (within 1.1 dx).
        let near = |i: usize, other: &[usize]| {
            other
                .iter()
                .any(|&j| (pt.pos[i] - pt.pos[j]).norm() < 1.1 * dx)
        };
        let wi: Vec<usize> = water.iter().cloned().filter(|&i| near(i, &air)).collect();
        let ai: Vec<usize> = air.iter().cloned().filter(|&i| near(i, &water)).collect();
        let ys = |v: &[usize]| v.iter().map(|&i| pt.pos[i].y).collect::<Vec<f64>>();
        let wy = ys(&wi);
        let ps = wy.iter().cloned().fold(f64::MIN, f64::max)
            - wy.iter().cloned().fold(f64::MAX, f64::min);
        worst_particle_spread = worst_particle_spread.max(ps);
        let frame = sim.frame();
        let p_of = |i: usize| frame.p[pt.id[i] as usize];
        let yi = 0.5
            * (wy.iter().sum::<f64>() / wy.len() as f64
                + ys(&ai).iter().sum::<f64>() / ai.len() as f64);
        let pw = wi
            .iter()
            .map(|&i| p_of(i) - rho_w * g * (yi - pt.pos[i].y))
            .sum::<f64>()
            / wi.len() as f64;
        let pa = ai
            .iter()
            .map(|&i| p_of(i) + rho_a * g * (pt.pos[i].y - yi))
            .sum::<f64>()
            / ai.len() as f64;
        if sim.time >= 0.5 {
            jumps.push(pw - pa);
        }
    }
    let jump = jumps.iter().sum::<f64>() / jumps.len() as f64;
    let step = rho_w * g * dx;
    println!(
        "interface spread (colour 0.5 contour) {:.3} dx; interface particles' spread {:.3} dx; \
         mean pressure jump {jump:.2} Pa = {:.3} rho_w g dx over {} samples",
        worst_spread / dx,
        worst_particle_spread / dx,
        jump / step,
        jumps.len()
    );
    assert!(worst_spread <= 0.5 * dx, "interface spread {worst_spread}");
    assert!(jump.abs() < 0.25 * step, "pressure jump {jump} Pa");
}

/// What one model shows of the cavity: the closure (time, height), and after
/// it the mean pressure of the trapped air (the air in the cavity at closure,
/// followed by identity) and of the water lining the cavity, every 0.01 s.
struct CavityRun {
    closure: Option<(f64, f64)>,
    trapped: usize,
    air_pressure: Vec<(f64, f64)>,
    lining_pressure: Vec<(f64, f64)>,
}

fn run_cavity(case: &sph_core::Case, end: f64) -> CavityRun {
    use sph_core::postprocess::{cavity, water_surface};
    let mut sim = Simulation::new(case).unwrap();
    let x0 = case.symmetry_plane().unwrap();
    let dx = case.resolution.dx;
    let top = case.water_top();
    let hb = case.body.as_ref().unwrap().half_breadth();
    let sph_core::body::Surface::Polygon { faces, .. } = &sim.body.as_ref().unwrap().surface else {
        panic!("the cavity case's body is a wedge");
    };
    let lid_offset = faces
        .iter()
        .map(|f| f.a.y.max(f.b.y))
        .fold(f64::MIN, f64::max);
    let mut out = CavityRun {
        closure: None,
        trapped: 0,
        air_pressure: vec![],
        lining_pressure: vec![],
    };
    let mut trapped: Vec<usize> = vec![];
    // The cavity must stay sealed for 3 samples (0.03 s): spray landing over
    // the lid seals it for a sample or two before the cavity walls meet.
    let mut run: Vec<(f64, f64, Vec<usize>)> = vec![];
    let mut next = 0.0;
    while sim.time < end {
        sim.step().unwrap();
        if sim.time < next {
            continue;
        }
        next += 0.01;
        let f = sim.frame();
        let kind = f.kind.clone();
        let vol: Vec<f64> = f.mass.iter().zip(&f.rho).map(|(m, r)| m / r).collect();
        let surf = water_surface(&sim.params.kernel, &f.pos, &kind, &vol);
        let lid = sim.body.as_ref().unwrap().keel.y + lid_offset;
        let c = cavity(&f.pos, &kind, &f.p, &surf, x0, lid, hb, top, dx);
        if out.closure.is_none() {
            if !c.sealed {
                run.clear();
                continue;
            }
            // The air in the cavity now is sealed in (ids index the frame).
            let air: Vec<usize> = (0..f.pos.len())
                .filter(|&i| {
                    kind[i] == Kind::Air as u8
                        && f.pos[i].x <= x0 + hb
                        && f.pos[i].y > lid
                        && f.pos[i].y < c.closure_y
                })
                .collect();
            run.push((sim.time, c.closure_y, air));
            if run.len() < 3 {
                continue;
            }
            let (t_c, y_c, air) = run.swap_remove(0);
            out.closure = Some((t_c, y_c));
            trapped = air;
            out.trapped = trapped.len();
        }
        if out.closure.is_some() {
            if !trapped.is_empty() {
                let p = trapped.iter().map(|&i| f.p[i]).sum::<f64>() / trapped.len() as f64;
                out.air_pressure.push((sim.time, p));
            }
            // The lining only while the cavity is there (not once its water
            // has closed down onto the lid).
            if c.sealed && c.lining_pressure.is_finite() {
                out.lining_pressure.push((sim.time, c.lining_pressure));
            }
        }
    }
    out
}

/// cases/wedge_cavity.toml at dx = 8 mm (B = 12.5 dx), single- and two-phase,
/// 0.32 s: in both the cavity behind the wedge closes. After closure, the
/// trapped air's pressure rises above atmospheric (zero gauge) in the two-phase
/// run, to more than half the hydrostatic pressure rho g d_c at the closure
/// depth d_c (and more than twice its value at closure), while the single-phase
/// cavity, empty, leaves the water lining it at the free surface's zero
/// pressure: on average over the samples while the cavity is sealed, within
/// 0.2 rho g d_c (the lining particles' pressure noise is about rho g d_c).
#[test]
fn sealed_cavity_pressure_rises_with_air_and_stays_zero_without() {
    let set = ["resolution.dx=0.008"];
    let two = run_cavity(&common::load("wedge_cavity.toml", &set), 0.32);
    let one = run_cavity(
        &common::load(
            "wedge_cavity.toml",
            &["resolution.dx=0.008", "air.enabled=false"],
        ),
        0.32,
    );
    let rho_g = 1000.0 * 9.81;
    let mean = |v: &[(f64, f64)]| v.iter().map(|x| x.1).sum::<f64>() / v.len() as f64;
    for (name, r) in [("two-phase", &two), ("single-phase", &one)] {
        println!(
            "{name}: closure {:?}, trapped air particles {}, air pressure {:?}, lining pressure {:?}",
            r.closure, r.trapped, r.air_pressure, r.lining_pressure
        );
    }
    let (tc2, yc2) = two.closure.expect("the two-phase cavity closes");
    let (tc1, yc1) = one.closure.expect("the single-phase cavity closes");
    let d2 = 0.8 - yc2;
    let d1 = 0.8 - yc1;
    println!(
        "closure: two-phase t = {tc2:.3} s, {d2:.4} m deep; single-phase t = {tc1:.3} s, {d1:.4} m deep"
    );
    assert!(two.trapped > 0, "no air was trapped");
    let p_max = two
        .air_pressure
        .iter()
        .map(|x| x.1)
        .fold(f64::MIN, f64::max);
    let p_first = two.air_pressure[0].1;
    assert!(
        p_max > 0.5 * rho_g * d2 && p_max > 2.0 * p_first.max(0.0),
        "trapped air pressure {:?} does not rise above 0.5 rho g d_c = {}",
        two.air_pressure,
        0.5 * rho_g * d2
    );
    assert!(one.air_pressure.is_empty());
    let lining = mean(&one.lining_pressure);
    assert!(
        lining.abs() < 0.2 * rho_g * d1,
        "single-phase cavity lining at {lining} Pa (0.2 rho g d_c = {})",
        0.2 * rho_g * d1
    );
}

/// The bubble's centroid height and rise velocity (Hysing et al. 2009: the
/// volume averages of y and v_y over the bubble).
fn bubble_centroid(sim: &Simulation) -> (f64, f64) {
    let pt = &sim.particles;
    let (mut v, mut y, mut u) = (0.0, 0.0, 0.0);
    for i in 0..pt.len() {
        if pt.kind[i] == Kind::Air {
            let vol = pt.mass[i] / pt.rho[i];
            v += vol;
            y += vol * pt.pos[i].y;
            u += vol * pt.vel[i].y;
        }
    }
    (y / v, u / v)
}

/// cases/rising_bubble.toml (Hysing et al. 2009, test case 2: density ratio
/// 1000, viscosity ratio 100, Eotvos 125) at its default dx = R/10, to t = 1.
/// Reference (MooNMD, sph-methods.md F.5): the rise velocity peaks at 0.2502
/// (t = 0.732); the centroid is at 0.6871 at t = 1. Checked: the peak rise
/// velocity over [0.1, 1] within 10 % and the centroid at t = 1 within 4 %
/// (the errors at this resolution; scripts/rising_bubble.py refines it), and no
/// air particle leaves the bubble's neighbourhood (the interface holds). The
/// side walls are free-slip, as in the benchmark: with no-slip sides (the
/// water's viscosity is high, Re = 35) the centroid lags by 4.4 % at t = 1 and
/// the peak velocity by 14 %.
#[test]
#[ignore = "long validation: bash scripts/validate.sh"]
fn rising_bubble_follows_hysing_test_case_2() {
    let case = common::load("rising_bubble.toml", &[]);
    let mut sim = Simulation::new(&case).unwrap();
    let mut v_max: (f64, f64) = (0.0, 0.0);
    while sim.time < 1.0 {
        sim.step().unwrap();
        let (_, v) = bubble_centroid(&sim);
        // After the acoustic start-up (a few crossings of the box, 2 m / 20 m/s),
        // in which the air's mean velocity spikes to 0.5 for about a millisecond.
        if sim.time > 0.1 && v > v_max.1 {
            v_max = (sim.time, v);
        }
    }
    let (yc, _) = bubble_centroid(&sim);
    let pt = &sim.particles;
    let far = (0..pt.len())
        .filter(|&i| pt.kind[i] == Kind::Air && (pt.pos[i].y - yc).abs() > 0.5)
        .count();
    let (e_v, e_y) = (v_max.1 / 0.2502 - 1.0, yc / 0.6871 - 1.0);
    println!(
        "rising bubble, dx = {}: peak rise velocity {:.4} at t = {:.3} ({:+.1} %), centroid at t = 1 {:.4} ({:+.1} %), {far} air particles astray",
        case.resolution.dx,
        v_max.1,
        v_max.0,
        100.0 * e_v,
        yc,
        100.0 * e_y
    );
    assert!(e_v.abs() < 0.10, "peak rise velocity {v_max:?}");
    assert!(e_y.abs() < 0.04, "centroid {yc}");
    assert_eq!(far, 0);
}

/// Failure mode (issue 8): the single-phase pair terms across the interface
/// (air.interface = "plain": (p_a + p_b) pressure, no Riemann state) are not
/// valid across the 1000:1 jump. In the still tank the air next to the water
/// feels the water's hydrostatic gradient through the kernel (about 830 g), the
/// interface breaks up within a few hundred steps, and the solver stops with a
/// diagnosis naming the air particles that left, instead of writing garbage.
#[test]
fn plain_terms_across_the_interface_break_it_up_and_the_run_stops() {
    let case = common::load("air_water_tank.toml", &["air.interface=plain"]);
    let mut sim = Simulation::new(&case).unwrap();
    let kind_of: Vec<Kind> = {
        let mut k = vec![Kind::Wall; sim.particles.len()];
        for i in 0..sim.particles.len() {
            k[sim.particles.id[i] as usize] = sim.particles.kind[i];
        }
        k
    };
    let err = loop {
        assert!(sim.time < 0.5, "the plain form survived 0.5 s");
        if let Err(e) = sim.step() {
            break e;
        }
    };
    println!("plain interface terms: {err}");
    assert!(err.count > 0);
    assert!(
        err.offenders
            .iter()
            .all(|o| kind_of[o.id as usize] == Kind::Air),
        "{err}"
    );
}

/// cases/gas_cylinder.toml: an air cylinder in a free square of water, its
/// air given 2 % over the atmosphere's pressure at the start, rings at
///     omega^2 = 2 gamma p_atm / (rho_w R^2 ln(R_c / R)),
/// R_c = 0.5902 a the conformal radius of the square of side a (the 2D
/// Minnaert frequency: linearised potential flow, the pressure zero at
/// the free surface, a uniform pressure in the air). With
/// `air.cavities = "adiabatic"` the period, from the sealed cavity's
/// pressure's upward zero crossings over two periods, is within 5 % of it
/// (the target; measured +0.7 %). The soft law would give the air
/// the stiffness rho0 c0^2 of its Tait law (48 kPa here, against
/// gamma p_atm = 14 kPa), 1.84 times the frequency.
#[test]
fn gas_cylinder_rings_at_the_2d_minnaert_frequency() {
    let case = common::load("gas_cylinder.toml", &[]);
    let mut sim = Simulation::new(&case).unwrap();
    let air = case.air.as_ref().unwrap();
    let (p_atm, gamma, rho_w) = (air.atmosphere, air.gamma, case.fluid.rho0);
    let (r0, side) = (air.region[0].radius.unwrap(), case.tank().width);
    let omega = (2.0 * gamma * p_atm / (rho_w * r0 * r0 * (0.5902 * side / r0).ln())).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega;
    let squeeze = 1.02f64.powf(1.0 / gamma);
    for i in 0..sim.particles.len() {
        if sim.particles.kind[i] == Kind::Air {
            sim.particles.rho_atm[i] = sim.particles.rho[i] / squeeze;
        }
    }
    let mut crossings = Vec::new();
    let mut last = (0.0, f64::NAN);
    let end = case.time.end.expect("the case gives time.end");
    while sim.time < end {
        sim.step().unwrap();
        let c = sim.sealed_cavities();
        assert_eq!(c.len(), 1, "t = {}: sealed cavities {c:?}", sim.time);
        let p = c[0].pressure;
        if last.1 < 0.0 && p >= 0.0 {
            // Linear interpolation to the zero.
            crossings.push(last.0 + (sim.time - last.0) * (-last.1) / (p - last.1));
        }
        last = (sim.time, p);
        if sim.step.is_multiple_of(400) {
            println!("t {:.5} p_c {p:.2} V {:.6e}", sim.time, c[0].volume);
        }
    }
    println!("crossings {crossings:?}, analytic period {period:.5} s");
    assert!(
        crossings.len() >= 2,
        "fewer than two upward zero crossings: {crossings:?}"
    );
    let measured = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    println!(
        "period {measured:.5} s against {period:.5} s ({:+.1} %)",
        100.0 * (measured / period - 1.0)
    );
    assert!(
        (measured / period - 1.0).abs() < 0.05,
        "period {measured} s, analytic {period} s"
    );
}

/// Open air keeps the soft law: in the air-water tank (an open layer, its
/// top a free surface) `air.cavities = "adiabatic"` finds no sealed cavity at
/// any step and the run is bit for bit the soft law's. (With the atmosphere's
/// air marked below a filling of 3/4, the layer's top row, which fills 0.79
/// to 0.84, was missed: the whole layer read as one sealed cavity, 354 Pa
/// over the atmosphere at the start, and air went under the interface.)
#[test]
fn open_air_keeps_the_soft_law() {
    let run = |law: &str| {
        let set = ["resolution.dx=0.02", &format!("air.cavities={law}")];
        let case = common::load("air_water_tank.toml", &set);
        let mut sim = Simulation::new(&case).unwrap();
        while sim.time < 0.2 {
            sim.step().unwrap();
            assert!(
                sim.sealed_cavities().is_empty(),
                "t = {}: {:?}",
                sim.time,
                sim.sealed_cavities()
            );
        }
        let f = sim.frame();
        (f.pos, f.rho, f.p)
    };
    assert!(
        run("soft") == run("adiabatic"),
        "the law changed an open tank"
    );
}
