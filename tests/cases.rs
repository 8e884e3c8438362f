//! The case files, the command line and the output folder: every shipped case
//! checks, bad input is refused with a message naming the key and writes
//! nothing, results do not depend on the thread count, and a run leaves
//! results.h5 / results.xdmf / summary.json as documented.

mod common;

use sph_core::Simulation;
use std::process::Command;

fn sph(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(args)
        .current_dir(common::root())
        .output()
        .expect("sph runs")
}

#[test]
fn shipped_cases_check() {
    for entry in std::fs::read_dir(common::root().join("cases")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let out = sph(&["check", path.to_str().unwrap()]);
            let text = String::from_utf8_lossy(&out.stdout);
            assert!(
                out.status.success(),
                "{}: {}",
                path.display(),
                String::from_utf8_lossy(&out.stderr)
            );
            assert!(
                text.contains("particles") && text.contains("first dt"),
                "{text}"
            );
        }
    }
}

/// One bad input per (what, override, needle) on the case text `base`.
fn with_sets<'a>(
    base: &str,
    list: impl IntoIterator<Item = (&'static str, &'a str, &'static str)>,
) -> Vec<(&'static str, String, Vec<String>, &'static str)> {
    list.into_iter()
        .map(|(what, o, needle)| (what, base.to_string(), vec![o.to_string()], needle))
        .collect()
}

/// (what is wrong, case text or override, words the message must contain)
fn bad_inputs() -> Vec<(&'static str, String, Vec<String>, &'static str)> {
    let good = std::fs::read_to_string(common::case_path("hydrostatic.toml")).unwrap();
    let set = |s: &str| vec![s.to_string()];
    let mut v = vec![
        (
            "syntax error",
            good.replace("[tank]", "[tank"),
            vec![],
            "TOML",
        ),
        (
            "unknown key",
            good.replace("width = 1.0", "width = 1.0\nwidht = 2.0"),
            vec![],
            "widht",
        ),
        (
            "wrong type",
            good.replace("width = 1.0", "width = \"wide\""),
            vec![],
            "width",
        ),
        (
            "negative spacing",
            good.clone(),
            set("resolution.dx=-0.01"),
            "resolution.dx",
        ),
        (
            "zero spacing",
            good.clone(),
            set("resolution.dx=0"),
            "resolution.dx",
        ),
        (
            "huge spacing",
            good.clone(),
            set("resolution.dx=5"),
            "resolution.dx",
        ),
        (
            "block outside the tank",
            good.replace("x = [0.0, 1.0]", "x = [0.0, 1.5]"),
            vec![],
            "water[0]",
        ),
        (
            "empty fluid",
            good.replace("[[water]]\nx = [0.0, 1.0]\ny = [0.0, 0.5]", ""),
            vec![],
            "empty fluid",
        ),
        (
            "unknown override",
            good.clone(),
            set("physics.viscosityy=1"),
            "viscosityy",
        ),
        (
            "override without =",
            good.clone(),
            set("resolution.dx"),
            "key=value",
        ),
        ("nan value", good.clone(), set("time.end=nan"), "time.end"),
        (
            "bad enum",
            good.clone(),
            set("physics.kernel=gaussian"),
            "kernel",
        ),
    ];
    // Unphysical or inconsistent values, each on its own key.
    v.extend(with_sets(
        &good,
        [
            (
                "overlapping blocks",
                "water=[{x=[0,0.6],y=[0,0.5]},{x=[0.4,1],y=[0,0.5]}]",
                "overlaps",
            ),
            (
                "out-of-range override index",
                "water.3.x=[0,1]",
                "out of range",
            ),
            ("negative sound speed", "fluid.c0=-5", "fluid.c0"),
            ("zero reference density", "fluid.rho0=0", "fluid.rho0"),
            ("zero end time", "time.end=0", "time.end"),
            ("CFL above 2", "time.cfl=3", "time.cfl"),
            (
                "h/dx out of range",
                "resolution.h_over_dx=5",
                "resolution.h_over_dx",
            ),
            ("no wall layers", "tank.layers=0", "tank.layers"),
            ("XSPH above 1", "physics.xsph_eps=1.5", "physics.xsph_eps"),
            ("negative viscosity", "physics.alpha=-0.1", "physics.alpha"),
            (
                "negative frame interval",
                "output.frame_interval=-1",
                "output.frame_interval",
            ),
            (
                "series every 0 steps",
                "output.series_every=0",
                "output.series_every",
            ),
            (
                "infinite gravity",
                "physics.gravity=[0,inf]",
                "physics.gravity",
            ),
            (
                "damping zone over half the tank",
                r#"damping=[{side="left",width=0.8}]"#,
                "damping[0].width",
            ),
            (
                "two zones on one side",
                r#"damping=[{side="left"},{side="left"}]"#,
                "damping[1].side",
            ),
            (
                "a running-mean time on a zone relaxing to rest",
                r#"damping=[{side="left",mean_time=0.1}]"#,
                "damping[0].mean_time",
            ),
            (
                "two running means",
                r#"damping=[{side="left",relax_to="mean",mean_time=0.1},{side="right",relax_to="mean"}]"#,
                "damping[1].mean_time",
            ),
            (
                "a negative running-mean time",
                r#"damping=[{side="left",relax_to="mean",mean_time=-1}]"#,
                "damping[0].mean_time",
            ),
            (
                "density band not around 1",
                "physics.density_band=[1.1, 2.0]",
                "physics.density_band",
            ),
            (
                "pulse of zero width",
                r#"pulse={shape="plane",center=[0.5,0.25],amplitude=1,width=0}"#,
                "pulse.width",
            ),
        ],
    ));
    let wedge = std::fs::read_to_string(common::case_path("wedge.toml")).unwrap();
    v.extend(with_sets(
        &wedge,
        [
            (
                "a Taylor correction of a shifting that is off",
                "physics.shifting_correction=taylor",
                "physics.shifting_correction",
            ),
            (
                "deadrise of 0 deg",
                "body.deadrise_deg=0",
                "body.deadrise_deg",
            ),
            (
                "deadrise of 90 deg",
                "body.deadrise_deg=90",
                "body.deadrise_deg",
            ),
            (
                "body outside the domain",
                "body.keel=[0.05,0.6]",
                "body.keel",
            ),
            ("negative entry speed", "body.speed=-1", "body.speed"),
            (
                "half-breadth under 4 dx",
                "body.half_breadth=0.005",
                "body.half_breadth",
            ),
            (
                "probe too far out",
                "body.probe_offset=3",
                "body.probe_offset",
            ),
            (
                "unknown probe method",
                "body.probe_method=nearest",
                "probe_method",
            ),
            (
                "nothing wetted",
                "body.wetted_fraction=0",
                "body.wetted_fraction",
            ),
            (
                "table motion without a table",
                "body.motion=table",
                "body.velocity_table",
            ),
            ("negative sea depth", "sea.depth=-1", "sea.depth"),
            (
                "a heel with a symmetry plane",
                "body.heel_deg=10",
                "body.heel_deg",
            ),
            ("a heel of 90 deg", "body.heel_deg=90", "body.heel_deg"),
            (
                "both a speed and a velocity",
                "body.velocity=[1,-5]",
                "body.velocity",
            ),
            (
                "mass on a body at constant speed",
                "body.mass=10",
                "body.motion",
            ),
        ],
    ));
    let drop = std::fs::read_to_string(common::case_path("wedge_drop.toml")).unwrap();
    v.extend(with_sets(
        &drop,
        [
            ("free body of zero mass", "body.mass=0", "body.mass"),
            (
                "free rotation without inertia",
                r#"body.free=["y","rotation"]"#,
                "body.inertia",
            ),
            (
                "sideways motion with a symmetry plane",
                r#"body.free=["x","y"]"#,
                "body.free",
            ),
            (
                "a degree of freedom listed twice",
                r#"body.free=["y","y"]"#,
                "body.free[1]",
            ),
            (
                "unknown degree of freedom",
                r#"body.free=["z"]"#,
                "body.free",
            ),
            (
                "negative release time",
                "body.release_time=-1",
                "body.release_time",
            ),
            (
                "a gauge off the body's surface",
                "body.gauges=[0.1, 0.5]",
                "body.gauges",
            ),
            (
                "a gauge on the half a symmetry plane leaves out",
                "body.gauges=[-0.1]",
                "body.gauges",
            ),
            ("a gauge at NaN", "body.gauges=[nan]", "body.gauges"),
            (
                "a shifting coefficient of zero",
                "physics.shifting_coef=0",
                "physics.shifting_coef",
            ),
            (
                "an unknown shifting",
                "physics.shifting=lind",
                "physics.shifting",
            ),
        ],
    ));
    let cylinder = std::fs::read_to_string(common::case_path("cylinder.toml")).unwrap();
    v.extend(with_sets(
        &cylinder,
        [
            (
                "a deadrise on a circle",
                "body.deadrise_deg=30",
                "body.deadrise_deg",
            ),
            ("a circle of zero radius", "body.radius=0", "body.radius"),
            ("a circle under 4 dx", "body.radius=0.005", "body.radius"),
            ("a heeled circle", "body.heel_deg=10", "body.heel_deg"),
            (
                "an outline given a radius",
                "body.shape=outline",
                "body.radius",
            ),
            (
                "a gauge beyond half the circle's perimeter",
                "body.gauges=[0.2]",
                "body.gauges",
            ),
        ],
    ));
    let square = cylinder.replace(
        "shape = \"circle\"\nradius = 0.055",
        "shape = \"outline\"\npoints = [[-0.05, 0.0], [0.05, 0.0], [0.05, 0.1], [-0.05, 0.1]]",
    );
    assert!(
        square.contains("points"),
        "cases/cylinder.toml's body changed"
    );
    v.extend(with_sets(
        &square,
        [
            (
                "an outline that crosses itself",
                "body.points=[[0,0],[0.1,0.1],[0.1,0],[0,0.1]]",
                "body.points",
            ),
            (
                "an outline edge shorter than dx",
                "body.points=[[0,0],[0.1,0],[0.1,0.001],[0,0.1]]",
                "body.points",
            ),
            (
                "an asymmetric outline with a symmetry plane",
                "body.points=[[-0.05,0],[0.08,0],[0.05,0.1],[-0.05,0.1]]",
                "body.points",
            ),
            (
                "an outline too thin for its particle layers",
                "body.points=[[0,0],[0.25,0.002],[-0.25,0.002]]",
                "body.outline",
            ),
            (
                "an outline of two points",
                "body.points=[[0,0],[0.1,0]]",
                "body.outline",
            ),
        ],
    ));
    let no_end = square.replace("end = 0.0186", "");
    assert!(
        !no_end.contains("end = "),
        "cases/cylinder.toml's time changed"
    );
    v.extend(with_sets(
        &no_end,
        [("an outline without time.end", "body.speed=2", "time.end")],
    ));
    let tank = std::fs::read_to_string(common::case_path("air_water_tank.toml")).unwrap();
    v.extend(with_sets(
        &tank,
        [
            ("air heavier than water", "air.rho0=2000", "air.rho0"),
            ("air exponent below 1", "air.gamma=0.5", "air.gamma"),
            ("negative air sound speed", "air.c0=-1", "air.c0"),
            ("air layer above the walls", "air.layer=1.0", "air.layer"),
            ("air layer thinner than dx", "air.layer=0.001", "air.layer"),
            ("no air at all", "air.layer=0", "air"),
            (
                "DBC walls with air",
                "physics.wall_model=dbc",
                "physics.wall_model",
            ),
            (
                "negative surface tension",
                "air.surface_tension=-1",
                "air.surface_tension",
            ),
            (
                "negative background pressure",
                "air.background_pressure=-5",
                "air.background_pressure",
            ),
            (
                "free slip on a side without a wall",
                r#"tank.free_slip=["top"]"#,
                "tank.free_slip[0]",
            ),
            (
                "bad air band",
                "air.density_band=[2, 3]",
                "air.density_band",
            ),
            (
                "a region both box and circle",
                r#"air.region=[{x=[0,0.1],y=[0,0.1],radius=0.05}]"#,
                "air.region[0]",
            ),
            (
                "a region outside the tank",
                r#"air.region=[{center=[0.9,0.1],radius=0.05}]"#,
                "air.region[0]",
            ),
            (
                "resolution levels in a two-phase run",
                "resolution.levels=2",
                "air: a two-phase run",
            ),
        ],
    ));
    // Resolution levels (levels.rs): their number, the zones, and the
    // physics the variable-resolution pass does not carry yet.
    let levels = |more: &[&str]| {
        let mut o = vec!["resolution.levels=3".to_string()];
        o.extend(more.iter().map(|m| m.to_string()));
        o
    };
    let zone = "resolution.zone=[{level=0,box=[0.4,0.6,0.2,1]}]";
    v.extend([
        (
            "more levels than the most",
            good.clone(),
            set("resolution.levels=5"),
            "resolution.levels",
        ),
        (
            "a zone in a uniform run",
            good.clone(),
            set(zone),
            "resolution.zone[0]",
        ),
        (
            "a zone of the background's level",
            good.clone(),
            levels(&["resolution.zone=[{level=2,box=[0.4,0.6,0.2,1]}]"]),
            "resolution.zone[0].level",
        ),
        (
            "an empty zone box",
            good.clone(),
            levels(&["resolution.zone=[{level=0,box=[0.6,0.4,0.2,1]}]"]),
            "resolution.zone[0].box",
        ),
        (
            "a zero transition band",
            good.clone(),
            levels(&[zone, "resolution.transition=0"]),
            "resolution.transition",
        ),
        (
            "level changes without levels",
            good.clone(),
            set("resolution.adapt=true"),
            "resolution.adapt",
        ),
        (
            "a zone following a body the case has not",
            good.clone(),
            levels(&[
                "resolution.adapt=true",
                "resolution.zone=[{level=0,box=[0.4,0.6,0.2,1],follow_body=true}]",
            ]),
            "resolution.zone[0].follow_body",
        ),
        (
            "a band about a body the case has not",
            good.clone(),
            levels(&[
                "resolution.adapt=true",
                "resolution.zone=[{level=0,band=0.1}]",
            ]),
            "resolution.zone[0].band",
        ),
        (
            "a zone with a box and a band",
            wedge.clone(),
            levels(&[
                "resolution.adapt=true",
                "resolution.zone=[{level=0,band=0.1,box=[0.4,0.6,0.2,1]}]",
            ]),
            "not both",
        ),
        (
            "a zone with neither a box nor a band",
            wedge.clone(),
            levels(&["resolution.adapt=true", "resolution.zone=[{level=0}]"]),
            "needs box",
        ),
        (
            "a band of negative width",
            wedge.clone(),
            levels(&[
                "resolution.adapt=true",
                "resolution.zone=[{level=0,band=-0.1}]",
            ]),
            "resolution.zone[0].band",
        ),
        (
            "a band without level changes",
            wedge.clone(),
            levels(&["resolution.zone=[{level=0,band=0.1}]"]),
            "resolution.zone[0].band",
        ),
        (
            "a band told to follow the body",
            wedge.clone(),
            levels(&[
                "resolution.adapt=true",
                "resolution.zone=[{level=0,band=0.1,follow_body=true}]",
            ]),
            "resolution.zone[0].follow_body",
        ),
        (
            "levels with particle shifting over gathered pairs",
            good.clone(),
            levels(&[
                zone,
                "physics.shifting=fickian",
                "resolution.pair_loop=gather",
            ]),
            "resolution.pair_loop",
        ),
        (
            "levels with the fused scheme",
            good.clone(),
            levels(&[zone, "time.scheme=symplectic_fused"]),
            "time.scheme",
        ),
    ]);
    v
}

#[test]
fn bad_input_is_refused_with_the_key_named_and_nothing_written() {
    let dir = common::scratch("bad_inputs");
    std::fs::create_dir_all(&dir).unwrap();
    for (what, text, overrides, needle) in bad_inputs() {
        let case_file = dir.join("case.toml");
        std::fs::write(&case_file, &text).unwrap();
        let out_dir = dir.join("out");
        let mut args = vec!["run".to_string(), case_file.display().to_string()];
        args.extend(["--out".to_string(), out_dir.display().to_string()]);
        for o in &overrides {
            args.extend(["--set".to_string(), o.clone()]);
        }
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = sph(&a);
        let err = String::from_utf8_lossy(&out.stderr);
        println!("{what}: {}", err.trim());
        assert!(!out.status.success(), "{what}: accepted");
        assert!(
            err.contains(needle),
            "{what}: message does not name `{needle}`: {err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{what}: not one line: {err}");
        assert!(!out_dir.exists(), "{what}: output written");
        // `check` refuses it too.
        let mut c = vec!["check", a[1]];
        for o in &overrides {
            c.extend(["--set", o.as_str()]);
        }
        assert!(!sph(&c).status.success(), "{what}: check accepted");
    }
}

/// An outline body's CSV file is read relative to the case file and refused,
/// naming the key, the file and the line, with nothing written: a value that
/// is not a number, an edge shorter than dx, crossing edges, a missing file.
#[test]
fn a_bad_outline_file_is_refused_naming_the_file_and_line() {
    let dir = common::scratch("bad_outline");
    std::fs::create_dir_all(dir.join("sections")).unwrap();
    let text = std::fs::read_to_string(common::case_path("cylinder.toml"))
        .unwrap()
        .replace(
            "shape = \"circle\"\nradius = 0.055",
            "shape = \"outline\"\noutline = \"sections/body.csv\"",
        );
    let case_file = dir.join("case.toml");
    std::fs::write(&case_file, &text).unwrap();
    let out_dir = dir.join("out");
    let cases = [
        ("x,y\n0,0\n0.1,zero\n0.1,0.1\n", "line 3"),
        ("x,y\n0,0\n0.1,0\n0.1,0.001\n0,0.1\n", "line 3"),
        ("0,0\n0.1,0.1\n0.1,0\n0,0.1\n", "crosses itself"),
    ];
    for (csv, needle) in cases {
        std::fs::write(dir.join("sections/body.csv"), csv).unwrap();
        let c = case_file.display().to_string();
        let o = out_dir.display().to_string();
        let out = sph(&["run", &c, "--out", &o]);
        let err = String::from_utf8_lossy(&out.stderr);
        println!("{needle}: {}", err.trim());
        assert!(!out.status.success(), "{needle}: accepted");
        for n in ["body.outline", "sections/body.csv", needle] {
            assert!(err.contains(n), "{needle}: the message lacks `{n}`: {err}");
        }
        assert!(!out_dir.exists(), "{needle}: output written");
    }
    std::fs::remove_file(dir.join("sections/body.csv")).unwrap();
    let out = sph(&["check", &case_file.display().to_string()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("cannot read"),
        "{err}"
    );
    // A good file: the case checks.
    std::fs::write(
        dir.join("sections/body.csv"),
        "x,y\n-0.05,0\n0.05,0\n0.05,0.1\n-0.05,0.1\n",
    )
    .unwrap();
    let out = sph(&["check", &case_file.display().to_string()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Each pair once within a block (`resolution.pair_loop = "half"`, the
/// default) against the plain gather (each pair twice): the same sums in
/// another order, so the states agree to round-off. Over both schemes, both
/// wall models, every density diffusion, and a body with a symmetry plane.
#[test]
fn the_half_pair_loop_matches_the_gather() {
    let run = |case: &sph_core::Case, steps: usize| {
        let mut sim = Simulation::new(case).unwrap();
        for _ in 0..steps {
            sim.step().unwrap();
        }
        let f = sim.frame();
        // By particle id: round-off can bin a particle on a cell edge apart.
        let mut by_id: Vec<usize> = (0..f.id.len()).collect();
        by_id.sort_by_key(|&i| f.id[i]);
        let pick = |i: &usize| (f.pos[*i], f.vel[*i], f.rho[*i]);
        (by_id.iter().map(pick).collect::<Vec<_>>(), sim.body_force)
    };
    let dam = ["resolution.dx=0.05"];
    let cases: Vec<(&str, &str, Vec<&str>, usize)> = vec![
        ("dam break", "dam_break.toml", dam.to_vec(), 300),
        (
            "dam break, verlet",
            "dam_break.toml",
            vec![dam[0], "time.scheme=verlet"],
            300,
        ),
        (
            "dam break, DBC",
            "dam_break.toml",
            vec![dam[0], "physics.wall_model=dbc"],
            300,
        ),
        (
            "dam break, symplectic fused",
            "dam_break.toml",
            vec![dam[0], "time.scheme=symplectic_fused"],
            300,
        ),
        (
            "dam break, verlet, laminar nu 1e-3, no diffusion",
            "dam_break.toml",
            vec![
                dam[0],
                "time.scheme=verlet",
                "physics.nu=1e-3",
                "physics.density_diffusion=none",
            ],
            300,
        ),
        (
            "dam break, DBC, verlet",
            "dam_break.toml",
            vec![dam[0], "physics.wall_model=dbc", "time.scheme=verlet"],
            300,
        ),
        (
            "wedge (half, body)",
            "wedge.toml",
            vec!["resolution.dx=0.005"],
            60,
        ),
        (
            "wedge (half, body), classic terms",
            "wedge.toml",
            vec![
                "resolution.dx=0.005",
                "physics.riemann=false",
                "physics.shifting=none",
                "physics.alpha=0.02",
                "physics.density_diffusion=molteni",
            ],
            60,
        ),
        (
            "wedge (half, body), verlet",
            "wedge.toml",
            vec!["resolution.dx=0.005", "time.scheme=verlet"],
            60,
        ),
        ("free drop", "wedge_drop.toml", vec![], 40),
        (
            // The fused pass takes shifting's sums and the Taylor gradient.
            "free drop, symplectic fused",
            "wedge_drop.toml",
            vec!["time.scheme=symplectic_fused"],
            40,
        ),
        (
            "dam break, riemann",
            "dam_break.toml",
            vec![dam[0], "physics.riemann=true", "physics.alpha=0"],
            300,
        ),
        (
            "wedge (half, body), riemann, shifting, verlet",
            "wedge.toml",
            vec![
                "resolution.dx=0.005",
                "physics.riemann=true",
                "physics.shifting=fickian",
                "time.scheme=verlet",
            ],
            60,
        ),
        (
            // The lattice at 3.5 mm puts a column of particles on the plane,
            // each its own image at r = 0.
            "wedge (half, body), riemann, particles on the symmetry plane",
            "wedge.toml",
            vec![
                "resolution.dx=0.0035",
                "physics.riemann=true",
                "physics.shifting=fickian",
            ],
            10,
        ),
        (
            // Symplectic: shifting's sums ride along in the density pass.
            "dam break, riemann, shifting with its Taylor correction",
            "dam_break.toml",
            vec![
                dam[0],
                "physics.riemann=true",
                "physics.alpha=0",
                "physics.shifting=fickian",
                "physics.shifting_correction=taylor",
            ],
            300,
        ),
        (
            "free drop, riemann",
            "wedge_drop.toml",
            vec!["physics.riemann=true", "physics.density_diffusion=none"],
            40,
        ),
        (
            "dam break, no diffusion",
            "dam_break.toml",
            vec![dam[0], "physics.density_diffusion=none"],
            200,
        ),
        (
            "dam break, Molteni",
            "dam_break.toml",
            vec![dam[0], "physics.density_diffusion=molteni"],
            200,
        ),
        (
            "dam break, Antuono",
            "dam_break.toml",
            vec![dam[0], "physics.density_diffusion=antuono"],
            200,
        ),
        (
            // Three levels: each particle looks as far as its widest pair,
            // and the images of the symmetry plane are of mixed levels.
            "wedge with levels (half, body)",
            "wedge_varres.toml",
            vec!["resolution.dx=0.005"],
            60,
        ),
        (
            // The Riemann terms with levels (shifting's sums need the half
            // pass with levels, so none here).
            "wedge with levels (half, body), riemann",
            "wedge_varres.toml",
            vec![
                "resolution.dx=0.005",
                "physics.riemann=true",
                "physics.alpha=0",
                "physics.density_diffusion=none",
            ],
            60,
        ),
        (
            "dam break with levels",
            "dam_break.toml",
            vec![
                dam[0],
                "resolution.levels=3",
                "resolution.zone=[{level=0,box=[0.0,0.6,0.0,0.6]},{level=1,box=[0.0,0.9,0.0,1.2]}]",
            ],
            300,
        ),
    ];
    for (name, file, sets, steps) in cases {
        let mut gather = sets.clone();
        gather.push("resolution.pair_loop=gather");
        let (a, fa) = run(&common::load(file, &sets), steps);
        let (b, fb) = run(&common::load(file, &gather), steps);
        assert_eq!(a.len(), b.len(), "{name}");
        let vmax = a.iter().map(|s| s.1.norm()).fold(0.0, f64::max);
        let (mut dx, mut dv, mut dr) = (0.0f64, 0.0f64, 0.0f64);
        for (s, t) in a.iter().zip(&b) {
            dx = dx.max((s.0 - t.0).norm());
            dv = dv.max((s.1 - t.1).norm());
            dr = dr.max((s.2 - t.2).abs() / s.2);
        }
        let df = (fa - fb).norm() / fa.norm().max(1e-30);
        println!("{name}: {steps} steps, |dx| {dx:.1e} m, |dv|/vmax {:.1e}, drho/rho {dr:.1e}, force {df:.1e}", dv / vmax);
        assert!(vmax > 0.1, "{name}: the water moved ({vmax} m/s)");
        assert!(
            dx < 1e-9 && dv < 1e-8 * vmax && dr < 1e-10,
            "{name}: the loops differ"
        );
        assert!(
            fa.norm() == 0.0 || df < 1e-7,
            "{name}: body force {fa} against {fb}"
        );
    }
}

/// The bare kernel sum over the half stencil (the floor `sph bench` reports
/// for the default pair loop) is the gather's sum, on a scene with walls and
/// one with a body and a symmetry plane.
#[test]
fn the_half_bare_sum_is_the_gather_sum() {
    for (file, sets) in [
        ("dam_break.toml", vec!["resolution.dx=0.05"]),
        ("wedge.toml", vec!["resolution.dx=0.005"]),
    ] {
        let mut sim = Simulation::new(&common::load(file, &sets)).unwrap();
        for _ in 0..20 {
            sim.step().unwrap();
        }
        let (mut gather, mut half) = (Vec::new(), Vec::new());
        sim.bare_kernel_sum(&mut gather);
        sim.bare_half_kernel_sum(&mut half);
        assert_eq!(gather.len(), half.len());
        let worst = gather
            .iter()
            .zip(&half)
            .map(|(g, h)| (g - h).abs() / g)
            .fold(0.0, f64::max);
        assert!(gather.iter().all(|g| *g > 0.0));
        assert!(worst < 1e-12, "{file}: sums differ by {worst:e}");
    }
}

/// The same steps on one thread and on two give identical bits.
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let run = |threads: usize, case: &sph_core::Case, steps: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = Simulation::new(case).unwrap();
            for _ in 0..steps {
                sim.step().unwrap();
            }
            let body = sim.body.as_ref().map(|b| (b.keel, b.kin));
            (
                sim.frame(),
                sim.kinetic_energy(),
                sim.dt,
                sim.body_force,
                body,
            )
        })
    };
    // The dam break for 300 steps, and every shipped case (at its own
    // resolution) for 40: identical bits on 1, 2 and 3 threads.
    let mut cases = vec![(
        "dam_break.toml, dx 0.05".to_string(),
        common::load("dam_break.toml", &["resolution.dx=0.05"]),
        300,
    )];
    // The Verlet scheme too: the dam break, the wedge (body, symmetry plane,
    // damping zones) and the free drop (a free body).
    cases.push((
        "dam_break.toml, dx 0.05, verlet".to_string(),
        common::load(
            "dam_break.toml",
            &["resolution.dx=0.05", "time.scheme=verlet"],
        ),
        300,
    ));
    cases.push((
        "wedge.toml, verlet".to_string(),
        common::load("wedge.toml", &["time.scheme=verlet"]),
        40,
    ));
    cases.push((
        "wedge_drop.toml, verlet".to_string(),
        common::load("wedge_drop.toml", &["time.scheme=verlet"]),
        40,
    ));
    // The fused symplectic scheme: a free body, shifting's sums in its pass.
    cases.push((
        "wedge_drop.toml, symplectic fused".to_string(),
        common::load("wedge_drop.toml", &["time.scheme=symplectic_fused"]),
        40,
    ));
    // Particles changing resolution level (`resolution.adapt`): by step 700
    // some have split and some merged.
    cases.push((
        "dam_break.toml, levels changing".to_string(),
        common::load(
            "dam_break.toml",
            &[
                "resolution.dx=0.05",
                "resolution.levels=2",
                "resolution.zone=[{level=0,box=[0,0.8,0,1.6]},{level=0,box=[1.3,4,0,0.3]}]",
                "resolution.adapt=true",
            ],
        ),
        700,
    ));
    // Bands about a falling body, its water changing level as they pass.
    cases.push((
        "wedge_drop_varres.toml, bands".to_string(),
        common::load(
            "wedge_drop_varres.toml",
            &[
                "resolution.dx=0.01",
                "resolution.zone=[{level=0,band=0.1},{level=1,band=0.2}]",
            ],
        ),
        300,
    ));
    // The corrections of the pressure field: Riemann pair terms and shifting.
    cases.push((
        "wedge.toml, riemann, shifting".to_string(),
        common::load(
            "wedge.toml",
            &["physics.riemann=true", "physics.shifting=fickian"],
        ),
        40,
    ));
    for entry in std::fs::read_dir(common::root().join("cases")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            cases.push((name.clone(), common::load(&name, &[]), 40));
        }
    }
    assert!(cases.len() >= 10, "{} cases", cases.len());
    for (name, case, steps) in &cases {
        let a = run(1, case, *steps);
        assert!(a.0.time > 0.0);
        for threads in [2, 3] {
            let b = run(threads, case, *steps);
            assert!(a.0 == b.0, "{name}: frames differ on {threads} threads");
            assert_eq!(a.1.to_bits(), b.1.to_bits(), "{name}: kinetic energy");
            assert_eq!(a.2.to_bits(), b.2.to_bits(), "{name}: dt");
            assert_eq!(a.3, b.3, "{name}: body force");
            assert_eq!(a.4, b.4, "{name}: body motion");
        }
        println!("{name}: {steps} steps, bit-identical on 1, 2 and 3 threads");
    }
}

#[test]
fn a_run_writes_hdf5_xdmf_and_summary() {
    let out = common::scratch("run_output");
    let o = out.display().to_string();
    let r = sph(&[
        "run",
        "cases/dam_break.toml",
        "--out",
        &o,
        "--set",
        "resolution.dx=0.1",
        "--set",
        "time.end=0.1",
        "--set",
        "output.frame_interval=0.05",
        "--threads",
        "2",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));

    let f = hdf5::File::open(out.join("results.h5")).unwrap();
    let case: hdf5::types::VarLenUnicode = f.attr("case").unwrap().read_scalar().unwrap();
    assert!(case.as_str().contains("dx = 0.1"));
    let frames = f.group("frames").unwrap().member_names().unwrap();
    assert_eq!(frames, vec!["000000", "000001", "000002"]);
    let last = f.group("frames/000002").unwrap();
    let t: f64 = last.attr("time").unwrap().read_scalar().unwrap();
    assert!((t - 0.1).abs() < 1e-12, "last frame at {t}");
    let pos = last.dataset("position").unwrap().read_2d::<f64>().unwrap();
    let n = pos.shape()[0];
    assert_eq!(pos.shape()[1], 2);
    for name in ["density", "pressure"] {
        assert_eq!(
            last.dataset(name).unwrap().read_1d::<f64>().unwrap().len(),
            n
        );
    }
    let ids = last.dataset("id").unwrap().read_1d::<u32>().unwrap();
    assert!(
        ids.iter().enumerate().all(|(i, &id)| id as usize == i),
        "frames are ordered by id"
    );
    let time = f.dataset("series/time").unwrap().read_1d::<f64>().unwrap();
    let ke = f
        .dataset("series/kinetic_energy")
        .unwrap()
        .read_1d::<f64>()
        .unwrap();
    assert!(time.len() >= 2 && time.len() == ke.len());
    assert!(time.as_slice().unwrap().windows(2).all(|w| w[1] > w[0]));

    let xdmf = std::fs::read_to_string(out.join("results.xdmf")).unwrap();
    assert_eq!(xdmf.matches("<Grid Name=\"frame").count(), 3);
    assert!(xdmf.contains("results.h5:/frames/000002/position"));
    // XDMF 3, whose polyvertex topology names its connectivity 0..n (meshio
    // reads it back: tests/python).
    assert!(xdmf.contains("<Xdmf Version=\"3.0\""));
    let conn = format!("results.h5:/polyvertex_{n}");
    assert_eq!(xdmf.matches(&conn).count(), 3, "{conn}");
    let ids = f
        .dataset(&format!("polyvertex_{n}"))
        .unwrap()
        .read_1d::<u32>()
        .unwrap();
    assert!(ids.iter().enumerate().all(|(i, &k)| k as usize == i));

    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "completed");
    assert_eq!(s["particles"].as_u64().unwrap() as usize, n);
    assert!(s["particle_steps_per_second"].as_f64().unwrap() > 0.0);

    // A second run into the same folder is refused without --overwrite.
    let again = sph(&[
        "run",
        "cases/dam_break.toml",
        "--out",
        &o,
        "--set",
        "resolution.dx=0.1",
    ]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--overwrite"));
}

/// A run killed with SIGKILL mid-way leaves every completed frame readable.
#[test]
fn a_killed_run_leaves_readable_frames() {
    let out = common::scratch("killed_run");
    let o = out.display().to_string();
    let mut child = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args([
            "run",
            "cases/dam_break.toml",
            "--out",
            &o,
            "--set",
            "resolution.dx=0.03",
            "--set",
            "output.frame_interval=0.002",
        ])
        .current_dir(common::root())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait for a few frames to be indexed, then kill without warning.
    let xdmf = out.join("results.xdmf");
    let start = std::time::Instant::now();
    loop {
        let n = std::fs::read_to_string(&xdmf)
            .map(|s| s.matches("<Grid Name=\"frame").count())
            .unwrap_or(0);
        if n >= 5 {
            break;
        }
        assert!(start.elapsed().as_secs() < 120, "run made no frames");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let f = hdf5::File::open(out.join("results.h5")).unwrap();
    let frames = f.group("frames").unwrap().member_names().unwrap();
    assert!(frames.len() >= 5, "{} frames", frames.len());
    for name in &frames {
        let g = f.group(&format!("frames/{name}")).unwrap();
        let pos = g.dataset("position").unwrap().read_2d::<f64>().unwrap();
        assert!(pos.iter().all(|x| x.is_finite()));
    }
}

/// A time step beyond the stable limit (CFL 2) blows up within a few steps: the
/// run stops with a diagnosis (quantity, particle ids and positions, step) in
/// its exit message and summary.json, and writes no frame of the bad state.
#[test]
fn an_unstable_run_stops_with_a_diagnosis() {
    let out = common::scratch("unstable_run");
    let o = out.display().to_string();
    let r = sph(&[
        "run",
        "cases/dam_break.toml",
        "--out",
        &o,
        "--set",
        "resolution.dx=0.05",
        "--set",
        "time.cfl=2",
        "--set",
        "time.cfl_force=2",
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success(), "an unstable run exited 0");
    let msg = err.lines().last().unwrap_or_default();
    println!("{msg}");
    assert!(
        msg.contains("unstable at step") && msg.contains("id ") && msg.contains("density"),
        "{msg}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "unstable");
    assert!(
        s["steps"].as_u64().unwrap() < 20,
        "detected late: {}",
        s["steps"]
    );
    let f = hdf5::File::open(out.join("results.h5")).unwrap();
    for name in f.group("frames").unwrap().member_names().unwrap() {
        let g = f.group(&format!("frames/{name}")).unwrap();
        let rho = g.dataset("density").unwrap().read_1d::<f64>().unwrap();
        assert!(
            rho.iter().all(|x| x.is_finite() && *x < 2000.0),
            "frame {name} holds the bad state"
        );
    }
}

/// Water thrown at a wall at 6 m/s with the simpler wall model (DBC) and a
/// sound speed only 3.3 x the impact speed: a particle goes through the wall.
/// The run stops within a few steps of it, naming the particle, and its last
/// frame is the last good state (flagged `last_good_state`), with every fluid
/// particle still inside the tank.
#[test]
fn a_particle_through_a_wall_stops_the_run_on_its_last_good_state() {
    let out = common::scratch("through_wall");
    let o = out.display().to_string();
    let r = sph(&[
        "run",
        "cases/hydrostatic.toml",
        "--out",
        &o,
        "--set",
        "physics.wall_model=dbc",
        "--set",
        "water=[{x=[0.0,1.0],y=[0.0,0.5],velocity=[-6.0,0.0]}]",
        "--set",
        "fluid.c0=20",
        "--set",
        "time.end=0.3",
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    let msg = err.lines().last().unwrap_or_default();
    println!("{msg}");
    assert!(!r.status.success());
    assert!(
        msg.contains("through a wall") && msg.contains("id "),
        "{msg}"
    );
    assert!(msg.contains("last good state"), "{msg}");
    let f = hdf5::File::open(out.join("results.h5")).unwrap();
    let frames = f.group("frames").unwrap();
    let mut names = frames.member_names().unwrap();
    names.sort();
    let last = frames.group(names.last().unwrap()).unwrap();
    assert_eq!(
        last.attr("last_good_state")
            .unwrap()
            .read_scalar::<u8>()
            .unwrap(),
        1
    );
    let t_last: f64 = last.attr("time").unwrap().read_scalar().unwrap();
    assert!(t_last > 0.0 && t_last < 0.3);
    let pos = last.dataset("position").unwrap().read_2d::<f64>().unwrap();
    let kind = last.dataset("kind").unwrap().read_1d::<u8>().unwrap();
    let case = common::load("hydrostatic.toml", &[]);
    let bounds = sph_core::params::Params::from_case(&case).bounds;
    for (k, p) in kind.iter().zip(pos.rows()) {
        if *k == 0 {
            let x = sph_core::Vec2::new(p[0], p[1]);
            assert!(bounds.contains(&x), "{x:?} outside");
        }
    }
}

/// A case too big for the machine is refused before anything is written, with
/// the spacing named: checked against a stated amount of memory (1 GB), and the
/// estimate that decides it within 5 % of the particles actually made.
#[test]
fn a_case_too_big_for_memory_is_refused() {
    let case = common::load("dam_break.toml", &["resolution.dx=0.005"]);
    let made = sph_core::scene::build_particles(&case).len() as f64;
    let est = case.estimated_particles();
    assert!((est / made - 1.0).abs() < 0.05, "estimate {est} vs {made}");
    let fine = common::load("dam_break.toml", &["resolution.dx=0.0005"]);
    let e = sph_io::runner::check_memory(&fine, Some(1 << 30))
        .unwrap_err()
        .to_string();
    println!("{e}");
    assert!(e.starts_with("resolution.dx:") && e.contains("GB"), "{e}");
    assert!(sph_io::runner::check_memory(&case, Some(1 << 30)).is_ok());
    assert!(sph_io::runner::available_memory().is_some_and(|m| m > 0));
}

/// A bounded mutation fuzz of the case reader on stable Rust (the cargo-fuzz
/// target in fuzz/ does the same with coverage guidance, on nightly): 6,000
/// mutants of the shipped cases (byte flips, cuts, duplications, and tokens
/// such as nan, -1, 1e308, brackets and quotes spliced in, with a fixed seed)
/// go through parse, overrides, resolve and validate; none may panic, and every
/// refusal is one line. Mutants that are accepted and small are also built and
/// stepped twice, which must not panic either.
#[test]
fn mutated_cases_never_panic() {
    const TOKENS: [&str; 16] = [
        "nan",
        "-1",
        "0",
        "1e308",
        "-inf",
        "[",
        "]",
        "{",
        "}",
        "=",
        "\"",
        "\n[body]\n",
        "\n[[damping]]\nside=\"top\"\n",
        "dx = 1e-9",
        "true",
        "[0.0, 0.0]",
    ];
    let mut texts = Vec::new();
    for entry in std::fs::read_dir(common::root().join("cases")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            texts.push(std::fs::read(&path).unwrap());
        }
    }
    // xorshift64*: a fixed, dependency-free stream.
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        state.wrapping_mul(0x2545_F491_4F6C_DD1D)
    };
    let (mut accepted, mut refused, mut stepped) = (0, 0, 0);
    for k in 0..6000 {
        let mut t = texts[k % texts.len()].clone();
        for _ in 0..1 + next() % 4 {
            let at = (next() as usize) % t.len().max(1);
            match next() % 4 {
                0 => t[at] = (next() % 128) as u8,
                1 => {
                    let end = (at + (next() % 20) as usize).min(t.len());
                    t.drain(at..end);
                }
                2 => {
                    let end = (at + (next() % 40) as usize).min(t.len());
                    let piece = t[at..end].to_vec();
                    t.splice(at..at, piece);
                }
                _ => {
                    let tok = TOKENS[(next() as usize) % TOKENS.len()].as_bytes();
                    t.splice(at..at, tok.iter().copied());
                }
            }
        }
        let text = String::from_utf8_lossy(&t).to_string();
        let result = std::panic::catch_unwind(|| sph_io::parse_case(&text, "mutant.toml", &[]));
        let Ok(result) = result else {
            panic!("mutant {k} panicked the reader:\n{text}");
        };
        match result {
            Ok(case) => {
                accepted += 1;
                if case.estimated_particles() < 5000.0 {
                    let run = std::panic::catch_unwind(|| {
                        let mut sim = Simulation::new(&case).unwrap();
                        let _ = sim.step();
                        let _ = sim.step();
                    });
                    assert!(run.is_ok(), "mutant {k} panicked the solver:\n{text}");
                    stepped += 1;
                }
            }
            Err(e) => {
                refused += 1;
                assert_eq!(e.to_string().lines().count(), 1, "mutant {k}: {e}");
            }
        }
    }
    println!("mutation fuzz: {accepted} accepted ({stepped} stepped), {refused} refused, no panic");
    assert!(
        refused > 1000 && accepted > 100,
        "{accepted} accepted, {refused} refused"
    );
}

/// A run whose frames would not fit on the disk is refused before anything is
/// written (checked against a stated 10 MB free); the real free space reads.
#[test]
fn a_run_too_big_for_the_disk_is_refused() {
    let case = common::load("dam_break.toml", &["resolution.dx=0.01"]);
    let out = common::scratch("disk_full");
    let e = sph_io::runner::check_disk(&case, &out, Some(10_000_000))
        .unwrap_err()
        .to_string();
    println!("{e}");
    assert!(
        e.contains("GB of frames") && e.contains("frame_interval"),
        "{e}"
    );
    assert!(!out.exists());
    assert!(sph_io::runner::check_disk(&case, &out, Some(1 << 40)).is_ok());
    assert!(sph_io::runner::free_disk(&out).is_some_and(|f| f > 0));
}
