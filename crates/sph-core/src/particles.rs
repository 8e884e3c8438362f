//! Particle storage: structure of arrays, kept sorted by cell so that the
//! neighbours of a particle are near it in memory.

use nalgebra::Vector2;

pub type Vec2 = Vector2<f64>;

/// What a particle is. Stored as a byte in the output (`kind` dataset).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    Fluid = 0,
    /// A fixed wall particle (tank walls).
    Wall = 1,
    /// A particle of the moving rigid body.
    Body = 2,
    /// Air, the light phase of a two-phase run (`Fluid` is then the water).
    Air = 3,
}

impl Kind {
    /// Water or air: a particle that moves with the flow.
    #[inline]
    pub fn is_fluid(self) -> bool {
        matches!(self, Kind::Fluid | Kind::Air)
    }

    /// Walls and bodies: boundary particles with the wall model's pressure.
    #[inline]
    pub fn is_solid(self) -> bool {
        !self.is_fluid()
    }
}

/// The evolving state and the derivatives of the last interaction pass.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    pub pos: Vec<Vec2>,
    pub vel: Vec<Vec2>,
    pub rho: Vec<f64>,
    pub mass: Vec<f64>,
    pub kind: Vec<Kind>,
    /// Stable identity, 0..n, that survives reordering.
    pub id: Vec<u32>,
    /// Time derivatives from the last interaction pass.
    pub acc: Vec<Vec2>,
    pub drho: Vec<f64>,
    /// XSPH velocity correction (Monaghan 1989), already multiplied by eps.
    pub xsph: Vec<Vec2>,
    /// Running mean of each particle's velocity, kept only when a damping
    /// zone relaxes towards it (`damping.rs`); else empty.
    pub vmean: Vec<Vec2>,
    /// Velocity and density one step back, the second leapfrog chain of the
    /// Verlet scheme (`solver`); else empty.
    pub vel_prev: Vec<Vec2>,
    pub rho_prev: Vec<f64>,
    /// The rates of the pass one step back, a and D: the fused symplectic
    /// scheme's predictor extrapolates from them and the last ones
    /// (`solver`); else empty.
    pub acc_prev: Vec<Vec2>,
    pub drho_prev: Vec<f64>,
    /// The density each air particle has at the atmosphere's pressure, held
    /// while its cavity is sealed, negative for the atmosphere's own air
    /// (`cavities.rs`; the adiabatic law of sealed air only, else empty).
    pub rho_atm: Vec<f64>,
    /// Each particle's resolution level, where the run has more than one
    /// (`levels.rs`: spacing 2^l dx, smoothing length 2^l h); else empty.
    pub level: Vec<u8>,
    /// Each particle's smoothing length, set with its level (`levels.rs`);
    /// else empty (all have `Params::h`).
    pub hsml: Vec<f64>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    pub fn push(&mut self, kind: Kind, pos: Vec2, vel: Vec2, rho: f64, mass: f64) {
        self.id.push(self.pos.len() as u32);
        self.pos.push(pos);
        self.vel.push(vel);
        self.rho.push(rho);
        self.mass.push(mass);
        self.kind.push(kind);
        self.acc.push(Vec2::zeros());
        self.drho.push(0.0);
        self.xsph.push(Vec2::zeros());
    }

    /// Particle i of `from` onto the end, with every array `from` keeps.
    pub fn push_from(&mut self, from: &Particles, i: usize) {
        self.pos.push(from.pos[i]);
        self.vel.push(from.vel[i]);
        self.rho.push(from.rho[i]);
        self.mass.push(from.mass[i]);
        self.kind.push(from.kind[i]);
        self.id.push(from.id[i]);
        self.acc.push(from.acc[i]);
        self.drho.push(from.drho[i]);
        self.xsph.push(from.xsph[i]);
        if !from.vmean.is_empty() {
            self.vmean.push(from.vmean[i]);
        }
        if !from.vel_prev.is_empty() {
            self.vel_prev.push(from.vel_prev[i]);
            self.rho_prev.push(from.rho_prev[i]);
        }
        if !from.acc_prev.is_empty() {
            self.acc_prev.push(from.acc_prev[i]);
            self.drho_prev.push(from.drho_prev[i]);
        }
        if !from.rho_atm.is_empty() {
            self.rho_atm.push(from.rho_atm[i]);
        }
        if !from.level.is_empty() {
            self.level.push(from.level[i]);
            self.hsml.push(from.hsml[i]);
        }
    }

    /// Drop the spare capacity left by building the scene one push at a time.
    pub fn shrink_to_fit(&mut self) {
        self.pos.shrink_to_fit();
        self.vel.shrink_to_fit();
        self.rho.shrink_to_fit();
        self.mass.shrink_to_fit();
        self.kind.shrink_to_fit();
        self.id.shrink_to_fit();
        self.acc.shrink_to_fit();
        self.drho.shrink_to_fit();
        self.xsph.shrink_to_fit();
        self.vmean.shrink_to_fit();
        self.vel_prev.shrink_to_fit();
        self.rho_prev.shrink_to_fit();
        self.acc_prev.shrink_to_fit();
        self.drho_prev.shrink_to_fit();
        self.rho_atm.shrink_to_fit();
        self.level.shrink_to_fit();
        self.hsml.shrink_to_fit();
    }

    /// Heap bytes held by the arrays.
    pub fn heap_bytes(&self) -> usize {
        vec_bytes(&self.pos)
            + vec_bytes(&self.vel)
            + vec_bytes(&self.rho)
            + vec_bytes(&self.mass)
            + vec_bytes(&self.kind)
            + vec_bytes(&self.id)
            + vec_bytes(&self.acc)
            + vec_bytes(&self.drho)
            + vec_bytes(&self.xsph)
            + vec_bytes(&self.vmean)
            + vec_bytes(&self.vel_prev)
            + vec_bytes(&self.rho_prev)
            + vec_bytes(&self.acc_prev)
            + vec_bytes(&self.drho_prev)
            + vec_bytes(&self.rho_atm)
            + vec_bytes(&self.level)
            + vec_bytes(&self.hsml)
    }

    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Reorder every array so that new index i holds old particle `order[i]`.
    /// `scratch` is reused between calls so the step loop does not allocate.
    pub fn permute(&mut self, order: &[u32], scratch: &mut Scratch) {
        fn gather<T: Copy + Send + Sync>(v: &mut Vec<T>, order: &[u32], tmp: &mut Vec<T>) {
            use rayon::prelude::*;
            tmp.clear();
            tmp.par_extend(order.par_iter().map(|&o| v[o as usize]));
            std::mem::swap(v, tmp);
        }
        gather(&mut self.pos, order, &mut scratch.v0);
        gather(&mut self.vel, order, &mut scratch.v0);
        gather(&mut self.acc, order, &mut scratch.v0);
        gather(&mut self.xsph, order, &mut scratch.v0);
        if !self.vmean.is_empty() {
            gather(&mut self.vmean, order, &mut scratch.v0);
        }
        if !self.vel_prev.is_empty() {
            gather(&mut self.vel_prev, order, &mut scratch.v0);
            gather(&mut self.rho_prev, order, &mut scratch.s0);
        }
        if !self.acc_prev.is_empty() {
            gather(&mut self.acc_prev, order, &mut scratch.v0);
            gather(&mut self.drho_prev, order, &mut scratch.s0);
        }
        if !self.rho_atm.is_empty() {
            gather(&mut self.rho_atm, order, &mut scratch.s0);
        }
        if !self.level.is_empty() {
            gather(&mut self.level, order, &mut scratch.b0);
            gather(&mut self.hsml, order, &mut scratch.s0);
        }
        gather(&mut self.rho, order, &mut scratch.s0);
        gather(&mut self.mass, order, &mut scratch.s0);
        gather(&mut self.drho, order, &mut scratch.s0);
        gather(&mut self.id, order, &mut scratch.u0);
        gather(&mut self.kind, order, &mut scratch.k0);
    }
}

/// Reusable buffers for [`Particles::permute`].
#[derive(Debug, Default)]
pub struct Scratch {
    v0: Vec<Vec2>,
    s0: Vec<f64>,
    u0: Vec<u32>,
    k0: Vec<Kind>,
    b0: Vec<u8>,
}

impl Scratch {
    pub fn heap_bytes(&self) -> usize {
        vec_bytes(&self.v0)
            + vec_bytes(&self.s0)
            + vec_bytes(&self.u0)
            + vec_bytes(&self.k0)
            + vec_bytes(&self.b0)
    }
}

/// Heap bytes a vector holds (its capacity), for the memory reports.
pub fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}
