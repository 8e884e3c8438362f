//! Checkpoints and restart: a run stopped (by request, by SIGINT, or killed
//! with SIGKILL) and continued with `--resume` writes exactly the bits an
//! uninterrupted run writes, and a killed run leaves every completed frame
//! readable.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{RwLock, RwLockReadGuard};
use std::time::{Duration, Instant};

/// A child process inherits the file descriptors open in this one at the fork,
/// and HDF5 opens its files without close-on-exec: a child started while
/// another test has a results.h5 open keeps that file's lock alive, and the
/// test's next open of it fails ("unable to lock file"). So in-process HDF5
/// work holds `hdf5_work()`, and starting a child holds the write side.
static HDF5: RwLock<()> = RwLock::new(());

fn hdf5_work() -> RwLockReadGuard<'static, ()> {
    HDF5.read().unwrap_or_else(|e| e.into_inner())
}

fn start(c: &mut Command) -> Child {
    let _fork = HDF5.write().unwrap_or_else(|e| e.into_inner());
    c.spawn().unwrap()
}

/// Stops the run once it has taken `at` steps.
struct StopAt(u64);
impl sph_io::Monitor for StopAt {
    fn progress(&mut self, p: &sph_io::Progress) {
        if p.step >= self.0 {
            self.0 = 0;
        }
    }
    fn stop_requested(&mut self) -> bool {
        self.0 == 0
    }
}

fn opts(out: &Path) -> sph_io::RunOptions {
    sph_io::RunOptions {
        out: out.to_path_buf(),
        overwrite: true,
        ..Default::default()
    }
}

/// Every dataset of results.h5 (frames, series, body), as raw bytes, by path.
fn h5_contents(path: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(g: &hdf5::Group, prefix: &str, out: &mut Vec<(String, Vec<u8>)>) {
        let mut names = g.member_names().unwrap();
        names.sort();
        for name in names {
            let full = format!("{prefix}/{name}");
            if let Ok(sub) = g.group(&name) {
                for a in sub.attr_names().unwrap() {
                    let v = sub
                        .attr(&a)
                        .unwrap()
                        .read_raw::<f64>()
                        .map(|v| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>());
                    if let Ok(v) = v {
                        out.push((format!("{full}@{a}"), v));
                    }
                }
                walk(&sub, &full, out);
            } else {
                let ds = g.dataset(&name).unwrap();
                let bytes = match ds.dtype().unwrap().size() {
                    1 => ds.read_raw::<u8>().unwrap(),
                    4 => ds
                        .read_raw::<u32>()
                        .unwrap()
                        .iter()
                        .flat_map(|x| x.to_le_bytes())
                        .collect(),
                    _ => ds
                        .read_raw::<f64>()
                        .unwrap()
                        .iter()
                        .flat_map(|x| x.to_le_bytes())
                        .collect(),
                };
                out.push((full, bytes));
            }
        }
    }
    let f = hdf5::File::open(path).unwrap();
    let mut out = Vec::new();
    walk(&f, "", &mut out);
    out
}

/// The outputs two runs must agree on, bit for bit.
fn assert_same_outputs(a: &Path, b: &Path) {
    let _h5 = hdf5_work();
    let (ha, hb) = (
        h5_contents(&a.join("results.h5")),
        h5_contents(&b.join("results.h5")),
    );
    assert_eq!(
        ha.iter().map(|x| &x.0).collect::<Vec<_>>(),
        hb.iter().map(|x| &x.0).collect::<Vec<_>>(),
        "different datasets"
    );
    for ((name, x), (_, y)) in ha.iter().zip(&hb) {
        assert!(x == y, "{name} differs");
    }
    for f in ["body.csv", "cp.csv", "probes.csv", "results.xdmf"] {
        let (pa, pb) = (a.join(f), b.join(f));
        if pa.exists() || pb.exists() {
            assert_eq!(
                std::fs::read(&pa).unwrap(),
                std::fs::read(&pb).unwrap(),
                "{f} differs"
            );
        }
    }
    assert!(
        !b.join("checkpoint.h5").exists(),
        "a finished run keeps no checkpoint"
    );
}

/// Stop at `stop_at` steps (with a checkpoint), resume, and compare with an
/// uninterrupted run.
fn stop_and_resume(name: &str, case: &sph_core::Case, stop_at: u64) {
    let h5 = hdf5_work();
    let whole = common::scratch(&format!("{name}_whole"));
    let s = sph_io::run_case(case, &opts(&whole), &mut sph_io::Quiet).unwrap();
    assert_eq!(s.status, "completed");
    assert!(s.steps > stop_at + 10, "{} steps only", s.steps);

    let parts = common::scratch(&format!("{name}_parts"));
    let s1 = sph_io::run_case(case, &opts(&parts), &mut StopAt(stop_at)).unwrap();
    assert_eq!(s1.status, "interrupted", "{}", s1.message);
    assert_eq!(s1.steps, stop_at);
    assert!(parts.join("checkpoint.h5").exists());
    let mut o = opts(&parts);
    o.overwrite = false;
    o.resume = true;
    let s2 = sph_io::run_case(case, &o, &mut sph_io::Quiet).unwrap();
    assert_eq!(s2.status, "completed", "{}", s2.message);
    assert_eq!(s2.steps, s.steps);
    assert_eq!(s2.resumed_from_step, Some(stop_at));
    drop(h5);
    assert_same_outputs(&whole, &parts);
}

/// The short runs that the resume tests stop and continue: a case file, the
/// overrides that make it small, and `extra`.
fn short(file: &str, small: &[&str], extra: &[&str]) -> sph_core::Case {
    common::load(file, &[small, extra].concat())
}

const DAM_BREAK: [&str; 3] = [
    "resolution.dx=0.05",
    "time.end=0.2",
    "output.frame_interval=0.05",
];
const WEDGE: [&str; 4] = [
    "resolution.dx=0.01",
    "sea.width=0.8",
    "sea.depth=0.4",
    "time.end=0.004",
];
const FREE_DROP: [&str; 4] = [
    "resolution.dx=0.02",
    "sea.width=1.0",
    "sea.depth=0.5",
    "time.end=0.004",
];

#[test]
fn a_resumed_dam_break_is_bit_identical() {
    // Stop between two frames, with series rows pending.
    let case = short(
        "dam_break.toml",
        &DAM_BREAK,
        &["output.probes=[[1.0, 0.1]]"],
    );
    stop_and_resume("restart_db", &case, 37);
}

#[test]
fn a_resumed_wedge_entry_is_bit_identical() {
    stop_and_resume("restart_wedge", &short("wedge.toml", &WEDGE, &[]), 53);
}

/// The Verlet scheme carries a second leapfrog chain (v and rho one step back)
/// and the previous step: resuming restores both, across the scheme's Euler
/// steps (every 40th), with and without a body (prescribed and free), a
/// symmetry plane and zones.
#[test]
fn a_resumed_verlet_run_is_bit_identical() {
    let verlet = ["time.scheme=verlet"];
    let case = short("dam_break.toml", &DAM_BREAK, &verlet);
    stop_and_resume("restart_db_verlet", &case, 39);
    let case = short("wedge.toml", &WEDGE, &verlet);
    stop_and_resume("restart_wedge_verlet", &case, 53);
    let case = short("wedge_drop.toml", &FREE_DROP, &verlet);
    stop_and_resume("restart_drop_verlet", &case, 41);
}

/// Shifting moves the particles after each step from the state alone, and the
/// Riemann terms add no state: a resumed run is still bit-identical.
#[test]
fn a_resumed_run_with_riemann_terms_and_shifting_is_bit_identical() {
    let extra = ["physics.riemann=true", "physics.shifting=fickian"];
    let case = short("wedge.toml", &WEDGE, &extra);
    stop_and_resume("restart_wedge_riemann", &case, 53);
    let case = short("wedge_drop.toml", &FREE_DROP, &extra);
    stop_and_resume("restart_drop_riemann", &case, 41);
    // Verlet shifts on a cell list it builds at the step's end, so that a
    // resumed run (which has none of the last step) does the same; the
    // Taylor correction moves both its densities (n and n-1).
    let verlet = [
        &extra[..],
        &["time.scheme=verlet", "physics.shifting_correction=taylor"],
    ]
    .concat();
    let case = short("wedge.toml", &WEDGE, &verlet);
    stop_and_resume("restart_wedge_riemann_verlet", &case, 53);
}

/// The fused symplectic scheme's predictor reads the last step's rates (a and
/// D), which the state carries: a resumed run is bit-identical, with a free
/// body, shifting and its Taylor correction (the drop case's own terms).
#[test]
fn a_resumed_fused_symplectic_run_is_bit_identical() {
    let fused = ["time.scheme=symplectic_fused"];
    let case = short("dam_break.toml", &DAM_BREAK, &fused);
    stop_and_resume("restart_db_fused", &case, 39);
    let case = short("wedge_drop.toml", &FREE_DROP, &fused);
    stop_and_resume("restart_drop_fused", &case, 41);
}

/// Sealed air under the adiabatic law carries each air particle's density
/// at the atmosphere's pressure (held while sealed) in the checkpoint.
#[test]
fn a_resumed_run_with_sealed_adiabatic_air_is_bit_identical() {
    let small = [
        "resolution.dx=0.005",
        "time.end=0.002",
        "output.frame_interval=0.0005",
    ];
    let case = short("gas_cylinder.toml", &small, &[]);
    stop_and_resume("restart_gas_cylinder", &case, 101);
    // The atmosphere's own air, marked once at the start, stays marked.
    let small = [
        "resolution.dx=0.05",
        "time.end=0.05",
        "air.cavities=adiabatic",
    ];
    let case = short("air_water_tank.toml", &small, &[]);
    stop_and_resume("restart_air_tank_adiabatic", &case, 31);
}

/// A run with resolution levels carries each particle's level and
/// smoothing length (levels.rs): the dam break with its column fine and the
/// tank beyond it coarse, and a frame's smoothing lengths compared too; and
/// one whose particles change level, so that their number and ids change.
#[test]
fn a_resumed_run_with_resolution_levels_is_bit_identical() {
    let levels = [
        "resolution.levels=2",
        "resolution.dx=0.025",
        "resolution.zone=[{level=0,box=[0,0.8,0,1.6]}]",
    ];
    let case = short("dam_break.toml", &DAM_BREAK, &levels);
    stop_and_resume("restart_db_levels", &case, 37);
    // With level changes (`resolution.adapt`): stopped at step 650 of 794,
    // after 8 splits and 4 merges and with more to come (kept short: a long
    // in-process run holds up the children the CLI tests start).
    let adapt = [
        "resolution.levels=2",
        "resolution.zone=[{level=0,box=[0,0.8,0,1.6]},{level=0,box=[1.3,4,0,0.3]}]",
        "resolution.adapt=true",
    ];
    let case = short("dam_break.toml", &DAM_BREAK, &adapt);
    stop_and_resume("restart_db_adapt", &case, 650);
    // Zones that follow a free body: their place and the water's h come
    // back from the body's state.
    let drop = ["resolution.dx=0.01", "time.end=0.006"];
    let case = short("wedge_drop_varres.toml", &drop, &[]);
    stop_and_resume("restart_drop_varres", &case, 60);
    // Bands about the falling body: their place comes back with the body.
    let bands = ["resolution.zone=[{level=0,band=0.1},{level=1,band=0.2}]"];
    let case = short("wedge_drop_varres.toml", &drop, &bands);
    stop_and_resume("restart_drop_bands", &case, 60);
}

#[test]
fn a_resumed_free_drop_is_bit_identical() {
    let case = short("wedge_drop.toml", &FREE_DROP, &[]);
    stop_and_resume("restart_drop", &case, 41);
}

#[test]
fn resume_refuses_a_different_case_and_a_finished_run() {
    let case = common::load("dam_break.toml", &["resolution.dx=0.1", "time.end=0.05"]);
    let out = common::scratch("restart_refuse");
    let _h5 = hdf5_work();
    let s = sph_io::run_case(&case, &opts(&out), &mut StopAt(5)).unwrap();
    assert_eq!(s.status, "interrupted");
    let other = common::load("dam_break.toml", &["resolution.dx=0.1", "time.end=0.06"]);
    let mut o = opts(&out);
    o.overwrite = false;
    o.resume = true;
    let e = sph_io::run_case(&other, &o, &mut sph_io::Quiet)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--resume") && e.contains("differs"), "{e}");
    let s = sph_io::run_case(&case, &o, &mut sph_io::Quiet).unwrap();
    assert_eq!(s.status, "completed");
    let e = sph_io::run_case(&case, &o, &mut sph_io::Quiet)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no checkpoint.h5"), "{e}");
}

fn sph_cmd(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sph"));
    c.args(args)
        .current_dir(common::root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

const CLI_CASE: [&str; 6] = [
    "--set",
    "resolution.dx=0.02",
    "--set",
    "time.end=0.25",
    "--set",
    "output.frame_interval=0.02",
];

fn cli_run(out: &Path, extra: &[&str]) -> std::process::Child {
    let o = out.display().to_string();
    let mut args = vec!["run", "cases/dam_break.toml", "--out", o.as_str()];
    args.extend(CLI_CASE);
    args.extend(extra);
    start(&mut sph_cmd(&args))
}

/// Wait until the run in `out` has a checkpoint and at least `frames` frames.
fn wait_for_progress(child: &mut std::process::Child, out: &Path, frames: usize) {
    let start = Instant::now();
    loop {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be stopped"
        );
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no checkpoint after 120 s"
        );
        if out.join("checkpoint.h5").exists() {
            let xdmf = std::fs::read_to_string(out.join("results.xdmf")).unwrap_or_default();
            if xdmf.matches("<Time ").count() >= frames {
                return;
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The uninterrupted CLI run, made once for the tests that compare with it.
fn reference_run() -> PathBuf {
    static WHOLE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    WHOLE
        .get_or_init(|| {
            let whole = common::scratch("restart_cli_whole");
            let st = cli_run(&whole, &[]).wait().unwrap();
            assert!(st.success());
            whole
        })
        .clone()
}

fn resume_cli(out: &Path) {
    let o = out.display().to_string();
    let mut args = vec![
        "run",
        "cases/dam_break.toml",
        "--out",
        o.as_str(),
        "--resume",
    ];
    args.extend(CLI_CASE);
    let r = start(&mut sph_cmd(&args)).wait_with_output().unwrap();
    assert!(
        r.status.success(),
        "resume failed: {}",
        String::from_utf8_lossy(&r.stderr)
    );
}

fn signal(child: &std::process::Child, sig: &str) {
    let st = start(Command::new("kill").args([sig, &child.id().to_string()]))
        .wait()
        .unwrap();
    assert!(st.success());
}

/// SIGKILL at an arbitrary moment (after the first checkpoint): every frame
/// already written reads back, and --resume finishes the run with the bits of
/// an uninterrupted one.
#[test]
fn a_killed_run_keeps_its_frames_and_resumes_bit_identically() {
    let whole = reference_run();
    let out = common::scratch("restart_cli_killed");
    let mut child = cli_run(&out, &["--checkpoint-every", "50"]);
    wait_for_progress(&mut child, &out, 4);
    signal(&child, "-KILL");
    child.wait().unwrap();
    // Whatever the moment of the kill, the frames on disk read back.
    let h5 = hdf5_work();
    let f = hdf5::File::open(out.join("results.h5")).expect("results.h5 opens after SIGKILL");
    let frames = f.group("frames").unwrap();
    let n = frames.len();
    assert!(n >= 4, "{n} frames");
    for name in frames.member_names().unwrap() {
        let pos = frames.dataset(&format!("{name}/position")).unwrap();
        assert!(pos.read_raw::<f64>().unwrap().iter().all(|x| x.is_finite()));
    }
    drop(frames);
    drop(f);
    drop(h5);
    resume_cli(&out);
    assert_same_outputs(&whole, &out);
}

/// SIGINT and SIGTERM stop at the next step boundary with a final checkpoint,
/// a clean file and status "interrupted"; --resume finishes bit-identically.
#[test]
fn sigint_stops_cleanly_with_a_checkpoint() {
    stop_by_signal("-INT", 3);
}

#[test]
fn sigterm_stops_cleanly_with_a_checkpoint() {
    stop_by_signal("-TERM", 5);
}

fn stop_by_signal(sig: &str, frames: usize) {
    let whole = reference_run();
    let out = common::scratch(&format!("restart_cli{sig}"));
    let mut child = cli_run(&out, &["--checkpoint-every", "50"]);
    wait_for_progress(&mut child, &out, frames);
    signal(&child, sig);
    let r = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(err.contains("--resume"), "{err}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"interrupted\""), "{summary}");
    resume_cli(&out);
    assert_same_outputs(&whole, &out);
}

/// `case` run by `ranks` ranks as threads of this process (sph-core's
/// LocalComm), each calling `run_case` with its handle, as `mpirun -np`
/// ranks do; rank 0's summary (it writes the folder).
fn split_run(
    case: &sph_core::Case,
    opts: &sph_io::RunOptions,
    ranks: usize,
    stop_at: Option<u64>,
) -> sph_io::Summary {
    let comms = sph_core::domain::LocalComm::group(ranks);
    std::thread::scope(|s| {
        let runs: Vec<_> = comms
            .into_iter()
            .map(|c| {
                let mut o = opts.clone();
                o.ranks = Some(sph_io::runner::Ranks(std::sync::Arc::new(c)));
                s.spawn(move || match stop_at {
                    Some(k) => sph_io::run_case(case, &o, &mut StopAt(k)).unwrap(),
                    None => sph_io::run_case(case, &o, &mut sph_io::Quiet).unwrap(),
                })
            })
            .collect();
        let mut all: Vec<sph_io::Summary> = runs.into_iter().map(|r| r.join().unwrap()).collect();
        let first = all.swap_remove(0);
        for other in &all {
            assert_eq!(
                (&other.status, other.steps, other.particles),
                (&first.status, first.steps, first.particles)
            );
        }
        first
    })
}

#[test]
fn a_split_run_writes_the_folder_one_process_writes_and_resumes_on_other_ranks() {
    // The wedge (body.csv, cp.csv, /body's probes) on 3 ranks writes the
    // one-process folder bit for bit; stopped there after 53 steps, its
    // checkpoint (gathered to rank 0) resumes on 2 ranks, and the folder is
    // still the uninterrupted one-process run's.
    let case = short("wedge.toml", &WEDGE, &[]);
    let h5 = hdf5_work();
    let whole = common::scratch("split_whole");
    let s = sph_io::run_case(&case, &opts(&whole), &mut sph_io::Quiet).unwrap();
    assert_eq!(s.status, "completed");
    let three = common::scratch("split_three");
    let s3 = split_run(&case, &opts(&three), 3, None);
    assert_eq!((s3.status.as_str(), s3.steps), ("completed", s.steps));
    assert_eq!(
        (s3.particles, s3.fluid_particles, s3.body_particles),
        (s.particles, s.fluid_particles, s.body_particles)
    );
    let parts = common::scratch("split_parts");
    let s1 = split_run(&case, &opts(&parts), 3, Some(53));
    assert_eq!(
        (s1.status.as_str(), s1.steps),
        ("interrupted", 53),
        "{}",
        s1.message
    );
    let mut o = opts(&parts);
    o.overwrite = false;
    o.resume = true;
    let s2 = split_run(&case, &o, 2, None);
    assert_eq!(
        (s2.status.as_str(), s2.steps),
        ("completed", s.steps),
        "{}",
        s2.message
    );
    assert_eq!(s2.resumed_from_step, Some(53));
    drop(h5);
    assert_same_outputs(&whole, &three);
    assert_same_outputs(&whole, &parts);
}

#[test]
fn a_split_run_stops_together_when_rank_0_cannot_write() {
    // Rank 0 refuses the folder (it already holds a run): every rank returns
    // that error, none waits for it.
    let case = short("dam_break.toml", &DAM_BREAK, &[]);
    let out = common::scratch("split_refused");
    let _h5 = hdf5_work();
    sph_io::run_case(&case, &opts(&out), &mut sph_io::Quiet).unwrap();
    let comms = sph_core::domain::LocalComm::group(2);
    let errors: Vec<String> = std::thread::scope(|s| {
        let runs: Vec<_> = comms
            .into_iter()
            .map(|c| {
                let mut o = opts(&out);
                o.overwrite = false;
                o.ranks = Some(sph_io::runner::Ranks(std::sync::Arc::new(c)));
                let case = &case;
                s.spawn(move || {
                    sph_io::run_case(case, &o, &mut sph_io::Quiet)
                        .unwrap_err()
                        .to_string()
                })
            })
            .collect();
        runs.into_iter().map(|r| r.join().unwrap()).collect()
    });
    assert!(errors[0].contains("already holds a run"), "{}", errors[0]);
    assert!(
        errors[1].contains("rank 0") && errors[1].contains("already holds a run"),
        "{}",
        errors[1]
    );
}
