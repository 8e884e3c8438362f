//! Physics validation at CI resolution: the hydrostatic tank and the dam break.
//! Finer runs are documented in docs/validation.md.

// Frames are structures of arrays: loops index several arrays by particle.
#![allow(clippy::needless_range_loop)]

mod common;

use sph_core::{Kind, Simulation};

/// Dam break, cases/dam_break.toml at dx = a/25. The surge front Z = x/a against
/// T = t sqrt(2g/a) up to T = 2.95 (the front reaches the far wall at Z = 4 near T = 3).
///
/// References (sph-methods.md F.1): Koshizuka & Oka (1996) give both their MPS
/// simulation and their experiment; Martin & Moyce (1952) the experiment (a = 2.25 in).
/// Inviscid particle methods run ahead of the experiments, whose gate took a
/// finite time to lift; the MPS front of the same paper is the like-for-like
/// reference and must agree within 10 %. Against the experiments the front is
/// checked within 25 % and the deviations printed for the record.
///
/// Every time scheme is held to these tolerances: the default symplectic
/// one, its one-pass form (`time.scheme = "symplectic_fused"`) and the
/// one-pass Verlet scheme (`time.scheme = "verlet"`).
#[test]
fn dam_break_front_follows_the_references() {
    for scheme in ["symplectic", "symplectic_fused", "verlet"] {
        dam_break_front(scheme);
    }
}

fn dam_break_front(scheme: &str) {
    let set = format!("time.scheme={scheme}");
    let case = common::load("dam_break.toml", &["resolution.dx=0.04", &set]);
    let a: f64 = 1.0;
    let g: f64 = 9.81;
    let dx = case.resolution.dx;
    let t_scale = (2.0 * g / a).sqrt();
    let mut sim = Simulation::new(&case).unwrap();
    let mut history: Vec<(f64, f64)> = vec![(0.0, 1.0)];
    while sim.time * t_scale < 2.95 {
        sim.step().unwrap_or_else(|e| panic!("{scheme}: {e}"));
        let p = &sim.particles;
        let front = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid)
            .map(|i| p.pos[i].x)
            .fold(f64::MIN, f64::max)
            + 0.5 * dx;
        history.push((sim.time * t_scale, front / a));
    }
    let z_at = |t: f64| -> f64 {
        let k = history.partition_point(|&(tt, _)| tt < t);
        let (t0, z0) = history[k - 1];
        let (t1, z1) = history[k];
        z0 + (z1 - z0) * (t - t0) / (t1 - t0)
    };
    let check = |name: &str, t: &[f64], z: &[f64], tol: f64| {
        let mut worst: f64 = 0.0;
        for (&ti, &zi) in t.iter().zip(z) {
            if ti > 2.95 {
                continue;
            }
            let zs = z_at(ti);
            let err = (zs - zi) / zi;
            println!(
                "{scheme}, {name}: T = {ti:.3}  Z = {zs:.3} (ref {zi:.3}, {:+.1} %)",
                100.0 * err
            );
            worst = worst.max(err.abs());
        }
        println!("{scheme}, {name}: worst {:.1} %", 100.0 * worst);
        assert!(
            worst < tol,
            "{scheme}, {name}: front off by {:.1} %",
            100.0 * worst
        );
    };
    check(
        "Koshizuka & Oka MPS",
        &[0.416, 0.778, 1.226, 1.536, 2.043, 2.278, 2.604, 2.943],
        &[1.091, 1.351, 1.771, 2.100, 2.707, 3.004, 3.481, 3.997],
        0.10,
    );
    check(
        "Koshizuka & Oka experiment",
        &[0.381, 0.769, 1.153, 1.537, 1.935, 2.323, 2.719],
        &[1.111, 1.252, 1.505, 1.892, 2.241, 2.615, 3.003],
        0.25,
    );
    check(
        "Martin & Moyce experiment",
        &[0.832, 1.219, 1.997, 2.547],
        &[1.217, 1.474, 2.292, 2.995],
        0.25,
    );
}

/// Every wall model and density-diffusion variant, and the one-pass
/// schemes, hold a still column: 2 s of
/// the hydrostatic tank at dx = H/10, no particle leaves the tank, the density
/// stays within 1 % of the hydrostatic start (c0 = 10 sqrt(2 g H) allows ~1 %),
/// and the bottom-row pressure, averaged over the last 0.5 s, lies within 5 %
/// of rho g H (extrapolated to the floor). DBC walls are known to push the fluid
/// off with a boundary layer and noisy pressure (Crespo et al. 2007; English et
/// al. 2022): measured +10 % here, checked within 15 %. The plain Molteni term
/// diffuses the hydrostatic density gradient itself, which is why the Fourtakas
/// and Antuono forms exist: measured -6.7 % after 2 s, checked within 10 %.
#[test]
fn wall_models_and_diffusion_variants_hold_a_still_column() {
    for (set, tol) in [
        ("physics.wall_model=dbc", 0.15),
        ("physics.density_diffusion=molteni", 0.10),
        ("physics.density_diffusion=fourtakas", 0.05),
        ("physics.density_diffusion=antuono", 0.05),
        ("physics.kernel=cubic_spline", 0.05),
        ("time.scheme=verlet", 0.05),
        ("time.scheme=symplectic_fused", 0.05),
    ] {
        let case = common::load(
            "hydrostatic.toml",
            &["resolution.dx=0.05", "time.end=2.0", set],
        );
        let rho0 = case.fluid.rho0;
        let mut sim = Simulation::new(&case).unwrap();
        let rho_start: Vec<f64> = sim.frame().rho;
        let mut bottom = (0.0, 0);
        while sim.time < 2.0 {
            sim.step().unwrap_or_else(|e| panic!("{set}: {e}"));
            if sim.time > 1.5 {
                let f = sim.frame();
                for i in 0..f.pos.len() {
                    if f.kind[i] == Kind::Fluid as u8 && f.pos[i].y < 0.05 {
                        bottom.0 += f.p[i] + rho0 * 9.81 * f.pos[i].y;
                        bottom.1 += 1;
                    }
                }
            }
        }
        let f = sim.frame();
        for i in 0..f.pos.len() {
            if f.kind[i] != Kind::Fluid as u8 {
                continue;
            }
            let p = f.pos[i];
            assert!(
                p.x > 0.0 && p.x < 1.0 && p.y > 0.0,
                "{set}: particle {} left",
                f.id[i]
            );
            let drho = (f.rho[i] - rho_start[i]).abs() / rho0;
            assert!(
                drho < 0.01,
                "{set}: density of {} moved by {drho:.4}",
                f.id[i]
            );
        }
        let pb = bottom.0 / bottom.1 as f64 / (rho0 * 9.81 * 0.5);
        println!("{set}: bottom pressure {pb:.4} rho g H");
        assert!(
            (pb - 1.0).abs() < tol,
            "{set}: bottom pressure {pb:.4} rho g H"
        );
    }
}

/// Damping zones leave still water still (issue 4): the hydrostatic tank with
/// zones along both sides and the bottom, 2 s at dx = H/10, ends with the
/// bottom-row pressure (mean over the last 0.5 s) within 1 % of rho g H of the
/// same run without zones, and no faster flow.
#[test]
fn damping_zones_keep_still_water_still() {
    let run = |zones: Option<&str>| {
        let mut set = vec!["resolution.dx=0.05", "time.end=2.0"];
        if let Some(z) = zones {
            set.push(z);
        }
        let case = common::load("hydrostatic.toml", &set);
        let rho0 = case.fluid.rho0;
        let mut sim = Simulation::new(&case).unwrap();
        let (mut pb, mut n, mut vmax) = (0.0, 0, 0.0f64);
        while sim.time < 2.0 {
            sim.step().unwrap();
            if sim.time > 1.5 {
                let f = sim.frame();
                for i in 0..f.pos.len() {
                    if f.kind[i] == Kind::Fluid as u8 {
                        vmax = vmax.max(f.vel[i].norm());
                        if f.pos[i].y < 0.05 {
                            pb += f.p[i] + rho0 * 9.81 * f.pos[i].y;
                            n += 1;
                        }
                    }
                }
            }
        }
        (pb / n as f64 / (rho0 * 9.81 * 0.5), vmax)
    };
    let (p_plain, v_plain) = run(None);
    let (p_zones, v_zones) = run(Some(
        r#"damping=[{side="left", width=0.15}, {side="right", width=0.15}, {side="bottom", width=0.15}]"#,
    ));
    println!("bottom pressure / rho g H: {p_plain:.4} without zones, {p_zones:.4} with; max speed {v_plain:.2e} vs {v_zones:.2e} m/s");
    assert!(
        (p_zones - 1.0).abs() < 0.01,
        "zones moved the bottom pressure"
    );
    assert!(v_zones <= v_plain * 1.01 + 1e-6, "zones drove a flow");
}

/// Hydrostatic tank, cases/hydrostatic.toml at dx = H/20, for N steps: 60,000
/// in CI (t = 15.6 s), 100,000 (t = 25.9 s) for the documented long run,
/// `SPH_LONG_RUN_STEPS=100000 cargo test --release --test validation hydrostatic
/// -- --nocapture`. Reference: p = rho0 g (H - y) (the Tait profile differs from
/// it by < 0.5 % at this c0, sph-methods.md F.2). Pressure is time-averaged
/// (samples every 0.1 s) and binned by depth in the tank's middle half.
/// Checks:
///   - settled (t in [8, 10] s): every bin within 2 % of rho0 g H of the reference;
///   - no drift: over the last 2 s every bin within 1 % of rho0 g H of its
///     settled value (and within 2 % of the reference);
///   - no particle lost: every step's check (through a wall, out of the tank,
///     density band, non-finite values) passes, and none sits within 0.2 dx of
///     the floor at the end;
///   - the kinetic energy decays: its mean over [8, 10] s is below 5 % of its
///     peak during the start-up transient.
#[test]
fn hydrostatic_tank_holds_the_pressure_profile_over_a_long_run() {
    let steps: u64 = std::env::var("SPH_LONG_RUN_STEPS")
        .ok()
        .map(|s| s.parse().expect("SPH_LONG_RUN_STEPS is a step count"))
        .unwrap_or(60_000);
    let case = common::load(
        "hydrostatic.toml",
        &["resolution.dx=0.025", "time.end=1000.0"],
    );
    let (h_water, width, g, nbins) = (0.5, 1.0, 9.81, 10);
    let rho0 = case.fluid.rho0;
    let mut sim = Simulation::new(&case).unwrap();
    let n_fluid = sim.particles.count(Kind::Fluid);
    // The run's end time, from its (nearly constant) step: dt is set by c0.
    let t_end = steps as f64 * sim.dt;
    assert!(
        t_end > 12.0,
        "{steps} steps reach only {t_end:.2} s; need more than 12 s"
    );
    let mut sums = [vec![0.0; nbins], vec![0.0; nbins]];
    let mut cnts = [vec![0usize; nbins], vec![0usize; nbins]];
    let mut next = 8.0;
    let mut ke_peak: f64 = 0.0;
    let (mut ke_late, mut n_late) = (0.0, 0);
    for k in 1..=steps {
        sim.step()
            .unwrap_or_else(|e| panic!("unstable after {k} steps: {e}"));
        let ke = sim.kinetic_energy();
        ke_peak = ke_peak.max(ke);
        if (8.0..=10.0).contains(&sim.time) {
            ke_late += ke;
            n_late += 1;
        }
        if sim.time < next {
            continue;
        }
        next = sim.time + 0.1;
        let w = if sim.time <= 10.0 {
            0
        } else if sim.time >= t_end - 2.0 {
            1
        } else {
            continue;
        };
        let f = sim.frame();
        for i in 0..f.pos.len() {
            let (x, y) = (f.pos[i].x, f.pos[i].y);
            if f.kind[i] != Kind::Fluid as u8 || !(0.25..0.75).contains(&(x / width)) {
                continue;
            }
            let b = ((y / h_water) * nbins as f64)
                .floor()
                .clamp(0.0, nbins as f64 - 1.0) as usize;
            // The deviation from the reference at the particle itself.
            sums[w][b] += f.p[i] - rho0 * g * (h_water - y);
            cnts[w][b] += 1;
        }
    }
    let scale = rho0 * g * h_water;
    let (mut settled, mut drift, mut worst): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for b in 0..nbins {
        assert!(cnts[0][b] > 0 && cnts[1][b] > 0, "bin {b} empty");
        let early = sums[0][b] / cnts[0][b] as f64 / scale;
        let late = sums[1][b] / cnts[1][b] as f64 / scale;
        println!(
            "depth bin {b}: deviation {:+.3} % of rho g H at [8, 10] s, {:+.3} % over the last 2 s",
            100.0 * early,
            100.0 * late
        );
        settled = settled.max(early.abs());
        drift = drift.max((late - early).abs());
        worst = worst.max(late.abs());
    }
    let dx = case.resolution.dx;
    let f = sim.frame();
    for i in 0..f.pos.len() {
        if f.kind[i] == Kind::Fluid as u8 {
            // No gap: the wall keeps particles about dx/2 from its face, not 2h.
            assert!(
                f.pos[i].y > 0.2 * dx,
                "particle {} too close to the floor",
                f.id[i]
            );
        }
    }
    let ke_late = ke_late / n_late as f64;
    println!(
        "hydrostatic: {steps} steps to t = {:.2} s; worst bin {:.3} % of rho g H settled, {:.3} % at the end, \
         drift {:.3} %; kinetic energy peak {ke_peak:.3e}, mean over [8, 10] s {ke_late:.3e} J/m; \
         {} of {n_fluid} fluid particles",
        sim.time,
        100.0 * settled,
        100.0 * worst,
        100.0 * drift,
        sim.particles.count(Kind::Fluid)
    );
    assert_eq!(sim.particles.count(Kind::Fluid), n_fluid);
    assert!(
        settled < 0.02,
        "settled profile off by {:.2} %",
        100.0 * settled
    );
    assert!(drift < 0.01, "profile drifted by {:.2} %", 100.0 * drift);
    assert!(worst < 0.02, "final profile off by {:.2} %", 100.0 * worst);
    assert!(ke_late < 0.05 * ke_peak, "kinetic energy did not decay");
}

/// A sound speed too low for the flow (issue: c0 below 10 x the fastest speed):
/// the dam break with c0 = 3 x its free-fall speed is warned about before it
/// runs, and its fluid is compressed by more than 1 % on average (the warning's
/// claim); with the default 10 x there is no warning and the mean density
/// deviation stays under 1 %. Measured over t < 0.6 s at dx = a/20.
#[test]
fn a_sound_speed_too_low_is_warned_and_compresses_the_fluid() {
    let mean_deviation = |factor: f64| -> (Vec<String>, f64) {
        let case = common::load(
            "dam_break.toml",
            &[
                "resolution.dx=0.05",
                "time.end=0.6",
                &format!("fluid.c0_factor={factor}"),
            ],
        );
        let warnings = case.warnings();
        let mut sim = Simulation::new(&case).unwrap();
        let rho0 = case.fluid.rho0;
        let mut worst: f64 = 0.0;
        while sim.time < 0.6 {
            sim.step().unwrap();
            let p = &sim.particles;
            let (mut sum, mut n) = (0.0, 0);
            for i in 0..p.len() {
                if p.kind[i] == Kind::Fluid {
                    sum += (p.rho[i] / rho0 - 1.0).abs();
                    n += 1;
                }
            }
            worst = worst.max(sum / n as f64);
        }
        (warnings, worst)
    };
    let (w3, d3) = mean_deviation(3.0);
    let (w10, d10) = mean_deviation(10.0);
    println!(
        "c0 = 3 x: mean density deviation up to {:.2} %, warnings {w3:?}; c0 = 10 x: {:.2} %, warnings {w10:?}",
        100.0 * d3,
        100.0 * d10
    );
    assert!(
        w3.iter().any(|w| w.starts_with("fluid.c0")),
        "no warning at 3 x"
    );
    assert!(w10.is_empty(), "warned at 10 x: {w10:?}");
    assert!(d3 > 0.01, "3 x compresses by only {d3}");
    assert!(d10 < 0.01, "10 x compresses by {d10}");
}

/// Failure mode, wall penetration (cases/wall_impact.toml): a slab hitting the
/// floor at 40 m/s with c0 only 5 x the impact speed (warned before the run)
/// goes through DBC walls first. The run stops with "through a wall", naming
/// particles that lie inside the wall band, within 600 steps; Adami walls at
/// the same settings last at least twice as many steps; at the case's own c0 =
/// 10 x the impact speed both models hold to the end (the cure).
#[test]
fn a_fast_impact_goes_through_dbc_walls_first_and_the_run_stops() {
    let run = |sets: &[&str]| -> (u64, Option<sph_core::Instability>) {
        let case = common::load("wall_impact.toml", sets);
        let mut sim = Simulation::new(&case).unwrap();
        let end = case.end_time();
        while sim.time < end * (1.0 - 1e-12) {
            if let Err(e) = sim.step() {
                return (e.step, Some(e));
            }
        }
        (sim.step, None)
    };
    let slow = ["fluid.c0=200"];
    assert!(
        common::load("wall_impact.toml", &slow)
            .warnings()
            .iter()
            .any(|w| w.starts_with("fluid.c0")),
        "c0 = 5 x the impact speed is not warned about"
    );
    let (dbc_steps, dbc) = run(&["fluid.c0=200", "physics.wall_model=dbc"]);
    let (adami_steps, adami) = run(&slow);
    let dbc = dbc.expect("DBC walls held a 40 m/s impact at c0 = 200 m/s");
    println!("dbc, c0 = 5 x: {dbc}");
    println!(
        "adami, c0 = 5 x: {}",
        adami.as_ref().map_or("held".into(), |e| e.to_string())
    );
    assert!(dbc.quantity.contains("through a wall"), "{dbc}");
    assert!(dbc_steps < 600, "detected late, at step {dbc_steps}");
    // The offenders lie in the wall band: below the floor or beside the sides.
    for o in &dbc.offenders {
        let (x, y) = (o.pos.x, o.pos.y);
        assert!(
            !(0.0..=0.4).contains(&x) || y < 0.0,
            "id {} at ({x}, {y}) is inside the tank",
            o.id
        );
    }
    assert!(
        adami_steps >= 2 * dbc_steps,
        "Adami walls failed at step {adami_steps}, DBC at {dbc_steps}"
    );
    for model in ["dbc", "adami"] {
        let (steps, err) = run(&[&format!("physics.wall_model={model}")]);
        assert!(err.is_none(), "{model} at c0 = 10 x: {}", err.unwrap());
        println!("{model}, c0 = 10 x: held for {steps} steps to the end");
    }
}

/// Failure mode, tensile instability (cases/tensile.toml: still water at a
/// uniform -5 kPa in a closed box, g = 0). Sampled every 0.05 s to t = 0.3 s,
/// the share of the fluid with a neighbour closer than 0.5 dx: the cubic
/// spline pairs up a third or more of the particles, the Wendland kernel a few
/// per cent; the same box under +5 kPa (compression) stays unclumped with
/// either kernel. The run warns (summary.json and stderr), naming particles.
#[test]
fn water_under_tension_clumps_far_more_with_the_cubic_spline() {
    let clumped = |sets: &[&str]| -> Vec<f64> {
        let case = common::load("tensile.toml", sets);
        let mut sim = Simulation::new(&case).unwrap();
        let fluid = sim.particles.count(Kind::Fluid) as f64;
        let dx = case.resolution.dx;
        let mut shares = Vec::new();
        for k in 1..=6 {
            while sim.time < 0.05 * k as f64 - 1e-12 {
                sim.step().unwrap();
            }
            shares.push(sim.clumped(0.5 * dx).0 as f64 / fluid);
        }
        shares
    };
    let mean = |v: &[f64]| v[1..].iter().sum::<f64>() / (v.len() - 1) as f64;
    let wendland = clumped(&[]);
    let cubic = clumped(&["physics.kernel=cubic_spline"]);
    let pressed_w = clumped(&["pulse.amplitude=5000"]);
    let pressed_c = clumped(&["pulse.amplitude=5000", "physics.kernel=cubic_spline"]);
    println!("clumped share every 0.05 s: wendland {wendland:.3?}, cubic spline {cubic:.3?}");
    println!("under compression: wendland {pressed_w:.3?}, cubic spline {pressed_c:.3?}");
    assert!(mean(&cubic) > 0.3, "cubic spline: {cubic:?}");
    assert!(mean(&wendland) < 0.1, "wendland: {wendland:?}");
    assert!(mean(&cubic) > 4.0 * mean(&wendland));
    for s in pressed_w.iter().chain(&pressed_c) {
        assert!(
            *s < 0.01,
            "clumping under compression: {pressed_w:?} {pressed_c:?}"
        );
    }
    // The run's warning, with the particles named.
    let case = common::load(
        "tensile.toml",
        &["physics.kernel=cubic_spline", "time.end=0.1"],
    );
    let out = common::run_into("tensile_cubic", &case);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let w = s["warnings"].as_array().unwrap();
    assert!(
        w.iter().any(|w| {
            let w = w.as_str().unwrap();
            w.starts_with("tensile instability") && w.contains("id ") && w.contains("step")
        }),
        "no clumping warning: {w:?}"
    );
}

/// Where the Verlet scheme fails without its Euler steps: the leapfrog's two
/// chains (even and odd steps) are free to drift apart, and with no Euler
/// step to tie them the dam break at dx = a/25 blows up before the surge
/// reaches the far wall (measured: step 3173, t = 0.58 s, a particle through
/// the floor at 19 m/s; a build with other rounding left the density band at
/// step 3605). With one
/// Euler step in 40 (the default) the same run completes and its front
/// follows the references (`dam_break_front_follows_the_references`).
#[test]
fn verlet_without_euler_steps_goes_unstable_in_the_dam_break() {
    let case = common::load(
        "dam_break.toml",
        &[
            "resolution.dx=0.04",
            "time.scheme=verlet",
            "time.verlet_euler_every=1000000000",
        ],
    );
    let end = case.time.end.unwrap();
    let mut sim = Simulation::new(&case).unwrap();
    let err = loop {
        if let Err(e) = sim.step() {
            break e;
        }
        assert!(
            sim.time < end,
            "the pure leapfrog held for the whole {end} s"
        );
    };
    println!("pure leapfrog: {err}");
    assert!(!err.offenders.is_empty(), "no particle named: {err}");
}
