//! Adaptive time step (Monaghan 1992; constants as Adami et al. 2012):
//!     dt = min( cfl h / (c0 + |v|max),  cfl_force sqrt(h / |a|max),  cfl_visc h^2 / nu )
//! The first is the acoustic CFL condition, the second keeps a particle from
//! moving more than a fraction of h under its acceleration in one step, the third
//! is the explicit diffusion limit of the laminar viscosity. A two-phase run
//! takes the faster sound speed and the larger viscosity of its two phases.

use crate::params::Params;

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepLimits {
    pub acoustic: f64,
    pub force: f64,
    pub viscous: f64,
}

impl StepLimits {
    pub fn new(prm: &Params, vmax: f64, amax: f64) -> Self {
        let h = prm.h;
        StepLimits {
            acoustic: prm.cfl * h / (prm.c_max() + vmax),
            force: if amax > 0.0 {
                prm.cfl_force * (h / amax).sqrt()
            } else {
                f64::INFINITY
            },
            viscous: if prm.nu_max() > 0.0 {
                prm.cfl_visc * h * h / prm.nu_max()
            } else {
                f64::INFINITY
            },
        }
    }

    pub fn dt(&self) -> f64 {
        self.acoustic.min(self.force).min(self.viscous)
    }
}
