//! The resolved numerical parameters of a run, derived once from the case.

use crate::config::{Case, DensityDiffusion, Scheme, WallModel, WallSlip};
use crate::eos::Tait;
use crate::kernel::Kernel;
use crate::particles::{Kind, Vec2};

#[derive(Debug, Clone)]
pub struct Params {
    pub dx: f64,
    pub h: f64,
    pub kernel: Kernel,
    pub eos: Tait,
    pub gravity: Vec2,
    pub alpha: f64,
    pub nu: f64,
    pub xsph_eps: f64,
    pub diffusion: DensityDiffusion,
    pub delta: f64,
    pub wall_model: WallModel,
    pub wall_slip: WallSlip,
    /// Riemann pair terms within a phase and with walls (`terms::riemann`).
    pub riemann: bool,
    /// Particle shifting (`shifting`), and its coefficient A.
    pub shifting: crate::config::Shifting,
    pub shifting_coef: f64,
    pub shifting_correction: crate::config::ShiftingCorrection,
    /// eta^2 = 0.01 h^2, the regulariser of 1/r^2 (Monaghan 1992).
    pub eta2: f64,
    pub cfl: f64,
    pub cfl_force: f64,
    pub cfl_visc: f64,
    pub scheme: Scheme,
    pub pair_loop: crate::config::PairLoop,
    /// Verlet: one step in this many is an Euler step.
    pub verlet_euler_every: u64,
    /// Expected fastest flow speed (used for c0 and the low-c0 warning).
    pub max_speed: f64,
    /// Damping zones (empty: none).
    pub damping: Vec<crate::damping::Zone>,
    /// The undisturbed water surface (m): the hydrostatic reference below it.
    pub water_top: f64,
    /// Symmetry plane, if the case models half the scene.
    pub mirror: Option<crate::cells::Mirror>,
    /// Fluid density band (x rho0) outside which the run is unstable.
    pub density_band: (f64, f64),
    /// Where fluid may be: a particle outside has gone through a wall or out of
    /// the tank.
    pub bounds: Bounds,
    /// The air phase of a two-phase run.
    pub air: Option<AirPhase>,
    /// Tank walls that stay free-slip under a no-slip `wall_slip`, and the
    /// tank's inner width and height (to tell a wall particle's side).
    pub free_slip: Vec<crate::config::Side>,
    pub tank: (f64, f64),
    /// Resolution levels (`levels.rs`); None: a uniform run.
    pub levels: Option<crate::levels::Levels>,
}

/// The light phase: its own equation of state and viscosity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirPhase {
    pub eos: Tait,
    pub nu: f64,
    /// Density band (x air rho0) outside which the run is unstable.
    pub density_band: (f64, f64),
    /// Surface tension of the interface (N/m; 0: none).
    pub sigma: f64,
    /// Background pressure added to both phases' laws (Pa).
    pub background: f64,
    /// Riemann (true) or plain pair terms across the interface.
    pub riemann: bool,
    /// Top of the air layer (m): the air's hydrostatic reference (its free
    /// surface, at zero gauge pressure).
    pub top: f64,
    /// The atmosphere's absolute pressure (Pa) where sealed cavities follow
    /// the adiabatic law (`air.cavities = "adiabatic"`); None: the soft law.
    pub adiabatic: Option<f64>,
}

impl AirPhase {
    /// The density of a bubble's air at rest under the water's gauge
    /// pressure `p`: the adiabatic gas law's, rho0 (1 + p / p_atm)^(1/gamma),
    /// where sealed air follows it (so that the bubble starts in balance),
    /// else the air's Tait law's.
    pub fn initial_density(&self, p: f64) -> f64 {
        match self.adiabatic {
            Some(p_atm) => self.eos.rho0 * (1.0 + p / p_atm).max(1e-6).powf(1.0 / self.eos.gamma),
            None => self.eos.density(p),
        }
    }
}

/// The region fluid particles may occupy: the tank, with half the wall
/// thickness of slack at each wall (a particle past the middle of a wall has
/// gone through it) and no limit above an open top. With a symmetry plane, at
/// most one spacing on its far side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl Bounds {
    fn of(case: &Case) -> Self {
        use crate::config::Side;
        let t = case.tank();
        let slack = 0.5 * case.wall_layers() as f64 * case.resolution.dx;
        let big = f64::INFINITY;
        let has = |s: Side| t.walls.contains(&s);
        let mut x = (
            if has(Side::Left) { -slack } else { -big },
            if has(Side::Right) {
                t.width + slack
            } else {
                big
            },
        );
        if let Some(x0) = case.symmetry_plane() {
            x.0 = x.0.max(x0 - case.resolution.dx);
        }
        let y = (
            if has(Side::Bottom) { -slack } else { -big },
            if has(Side::Top) {
                t.height + slack
            } else {
                big
            },
        );
        Bounds { x, y }
    }

    pub fn contains(&self, p: &Vec2) -> bool {
        p.x >= self.x.0 && p.x <= self.x.1 && p.y >= self.y.0 && p.y <= self.y.1
    }
}

impl Params {
    /// Whether a boundary particle shows no tangential stress to the fluid:
    /// every wall when `wall_slip` is free, else the walls of `free_slip` sides.
    #[inline]
    pub fn slips(&self, k: Kind, p: &Vec2) -> bool {
        use crate::config::Side;
        if self.wall_slip == WallSlip::Free {
            return true;
        }
        if k != Kind::Wall || self.free_slip.is_empty() {
            return false;
        }
        let on = |s: Side| self.free_slip.contains(&s);
        (p.x < 0.0 && on(Side::Left))
            || (p.x > self.tank.0 && on(Side::Right))
            || (p.y < 0.0 && on(Side::Bottom))
            || (p.y > self.tank.1 && on(Side::Top))
    }

    /// The equation of state of a fluid particle's phase.
    #[inline]
    pub fn eos_of(&self, k: Kind) -> &Tait {
        match (k, &self.air) {
            (Kind::Air, Some(a)) => &a.eos,
            _ => &self.eos,
        }
    }

    /// Pressure of a fluid particle from its density (with a two-phase run's
    /// background pressure).
    #[inline]
    pub fn pressure(&self, k: Kind, rho: f64) -> f64 {
        match &self.air {
            None => self.eos.pressure(rho),
            Some(a) => self.eos_of(k).pressure(rho) + a.background,
        }
    }

    /// The background pressure of a two-phase run (0 otherwise).
    #[inline]
    pub fn background(&self) -> f64 {
        self.air.map_or(0.0, |a| a.background)
    }

    /// rho0 and the density band of a phase: (rho0, lo, hi).
    #[inline]
    pub fn band_of(&self, k: Kind) -> (f64, f64, f64) {
        match (k, &self.air) {
            (Kind::Air, Some(a)) => (a.eos.rho0, a.density_band.0, a.density_band.1),
            _ => (self.eos.rho0, self.density_band.0, self.density_band.1),
        }
    }

    /// Dynamic viscosity rho0 nu of a phase.
    #[inline]
    pub fn mu(&self, k: Kind) -> f64 {
        match (k, &self.air) {
            (Kind::Air, Some(a)) => a.eos.rho0 * a.nu,
            _ => self.eos.rho0 * self.nu,
        }
    }

    /// Reference sound speed of a phase.
    #[inline]
    pub fn c0_of(&self, k: Kind) -> f64 {
        self.eos_of(k).c0
    }

    /// The fastest sound speed of the run's phases.
    pub fn c_max(&self) -> f64 {
        self.air.map_or(self.eos.c0, |a| a.eos.c0.max(self.eos.c0))
    }

    /// The largest kinematic viscosity of the run's phases.
    pub fn nu_max(&self) -> f64 {
        self.air.map_or(self.nu, |a| a.nu.max(self.nu))
    }

    /// The still, hydrostatic gauge pressure at a point: zero at the top of the
    /// highest fluid, the weight of the air layer on the water.
    #[inline]
    pub fn p_ref(&self, p: &Vec2) -> f64 {
        let g = (-self.gravity.y).max(0.0);
        match &self.air {
            None => self.eos.rho0 * g * (self.water_top - p.y).max(0.0),
            Some(a) => {
                let air = a.eos.rho0 * g * (a.top - p.y.max(self.water_top)).max(0.0);
                if p.y < self.water_top {
                    self.eos.rho0 * g * (self.water_top - p.y) + air
                } else {
                    air
                }
            }
        }
    }

    /// The reference (still, hydrostatic) density of a particle's phase at a point.
    #[inline]
    pub fn rho_ref(&self, k: Kind, p: &Vec2) -> f64 {
        self.eos_of(k).density(self.p_ref(p))
    }
}

impl Params {
    pub fn from_case(case: &Case) -> Self {
        let h = case.h();
        let c0 = case.c0();
        let p = &case.physics;
        Params {
            dx: case.resolution.dx,
            h,
            kernel: Kernel::new(p.kernel, h),
            eos: Tait::new(case.fluid.rho0, c0, case.fluid.gamma),
            gravity: Vec2::new(p.gravity[0], p.gravity[1]),
            alpha: p.alpha,
            nu: p.nu,
            xsph_eps: p.xsph_eps,
            diffusion: p.density_diffusion,
            delta: p.delta,
            wall_model: p.wall_model,
            wall_slip: p.wall_slip,
            riemann: p.riemann,
            shifting: p.shifting,
            shifting_coef: p.shifting_coef,
            shifting_correction: p.shifting_correction,
            eta2: 0.01 * h * h,
            cfl: case.time.cfl,
            cfl_force: case.time.cfl_force,
            cfl_visc: case.time.cfl_visc,
            scheme: case.time.scheme,
            pair_loop: case.resolution.pair_loop,
            verlet_euler_every: case.time.verlet_euler_every,
            max_speed: case.max_speed(),
            damping: crate::damping::zones(case),
            water_top: case.water_top(),
            mirror: case.symmetry_plane().map(|x0| crate::cells::Mirror { x0 }),
            density_band: (p.density_band[0], p.density_band[1]),
            bounds: Bounds::of(case),
            free_slip: case.tank().free_slip.clone(),
            tank: (case.tank().width, case.tank().height),
            levels: crate::levels::Levels::of(case),
            air: case.air.as_ref().map(|a| AirPhase {
                eos: Tait::new(a.rho0, case.air_c0().expect("air is present"), a.gamma),
                nu: a.nu,
                density_band: (a.density_band[0], a.density_band[1]),
                sigma: a.surface_tension,
                background: a.background_pressure,
                riemann: a.interface == crate::config::InterfaceForm::Riemann,
                top: case.water_top() + a.layer,
                adiabatic: (a.cavities == crate::config::CavityLaw::Adiabatic)
                    .then_some(a.atmosphere),
            }),
        }
    }
}
