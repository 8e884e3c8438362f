//! Two-phase air-water runs: the still interface (cases/air_water_tank.toml).

// Particle loops index several arrays by particle.
#![allow(clippy::needless_range_loop)]

mod common;

use sph_core::{Kind, Simulation, Vec2};

/// The water fraction C(x) = sum_water W V / sum_fluid W V (Shepard colour
/// function); the interface is its 0.5 contour.
fn water_fraction(sim: &Simulation, x: &Vec2) -> f64 {
    let pt = &sim.particles;
    let k = &sim.params.kernel;
    let (mut num, mut den) = (0.0, 0.0);
    sim.cells()
        .for_each_neighbour(&pt.pos, x, k.support().powi(2), None, |b, _, r2, _| {
            if pt.kind[b].is_fluid() {
                let wv = k.w(r2.sqrt()) * pt.mass[b] / pt.rho[b];
                den += wv;
                if pt.kind[b] == Kind::Fluid {
                    num += wv;
                }
            }
        });
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// The height of the C = 0.5 contour above x, by bisection in [lo, hi].
fn interface_height(sim: &Simulation, x: f64, lo: f64, hi: f64) -> f64 {
    let (mut a, mut b) = (lo, hi);
    for _ in 0..30 {
        let m = 0.5 * (a + b);
        if water_fraction(sim, &Vec2::new(x, m)) >= 0.5 {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Still air (1.204 kg/m^3) over still water, 2 s at dx = 1 cm (25 spacings of
/// each). Checks, sampled every 0.05 s:
/// - the interface (the 0.5 contour of the colour function, at stations 2h
///   clear of the walls) stays flat: its vertical spread is within 0.5 dx;
/// - no particle changes side: every water particle stays below the initial
///   interface and every air particle above it;
/// - the pressure is continuous across the interface: the water's and the air's
///   pressures, each carried hydrostatically from its particles next to the
///   interface to the interface, agree on average over t in [0.5, 2] s within
///   0.2 rho_w g dx (the water's own acoustic noise there is about 0.5 rho_w g dx).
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
        next += 0.05;
        let hs: Vec<f64> = stations
            .iter()
            .map(|&x| interface_height(&sim, x, y0 - 5.0 * dx, y0 + 5.0 * dx))
            .collect();
        let spread = hs.iter().cloned().fold(f64::MIN, f64::max)
            - hs.iter().cloned().fold(f64::MAX, f64::min);
        worst_spread = worst_spread.max(spread);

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
    assert!(jump.abs() < 0.2 * step, "pressure jump {jump} Pa");
}
