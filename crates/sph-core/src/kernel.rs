//! Smoothing kernels in 2D, support radius 2h.
//!
//! Both kernels are written in q = r/h. `w` is the kernel value and `f` is
//! F(r) = (1/r) dW/dr, so that grad_a W_ab = F(r_ab) r_ab. F is finite at r = 0,
//! which lets pair loops use it without a division by r.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use wide::f64x4;

/// Which kernel the case uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// Wendland C2 (Wendland 1995), 2D normalisation 7/(4 pi h^2). No pairing
    /// instability, so it is the default.
    #[default]
    Wendland,
    /// Cubic B-spline (Monaghan & Lattanzio 1985), 2D normalisation 10/(7 pi h^2).
    CubicSpline,
}

/// A kernel with its smoothing length baked in.
#[derive(Debug, Clone, Copy)]
pub struct Kernel {
    pub kind: KernelKind,
    pub h: f64,
    inv_h: f64,
    /// Normalisation sigma / h^2.
    norm: f64,
}

impl Kernel {
    pub fn new(kind: KernelKind, h: f64) -> Self {
        let sigma = match kind {
            KernelKind::Wendland => 7.0 / (4.0 * PI),
            KernelKind::CubicSpline => 10.0 / (7.0 * PI),
        };
        Kernel {
            kind,
            h,
            inv_h: 1.0 / h,
            norm: sigma / (h * h),
        }
    }

    /// The kernel of the mean smoothing length (h_a + h_b) / 2, with one
    /// division (variable resolution builds one per pair, `levels.rs`).
    #[inline(always)]
    pub fn of_mean(kind: KernelKind, h_a: f64, h_b: f64) -> Self {
        let sigma = match kind {
            KernelKind::Wendland => 7.0 / (4.0 * PI),
            KernelKind::CubicSpline => 10.0 / (7.0 * PI),
        };
        let inv_h = 2.0 / (h_a + h_b);
        Kernel {
            kind,
            h: 0.5 * (h_a + h_b),
            inv_h,
            norm: sigma * inv_h * inv_h,
        }
    }

    /// Support radius 2h.
    #[inline]
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// W(r).
    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        match self.kind {
            // W = sigma (1 - q/2)^4 (2q + 1)
            KernelKind::Wendland => {
                let t = 1.0 - 0.5 * q;
                let t2 = t * t;
                self.norm * t2 * t2 * (2.0 * q + 1.0)
            }
            // W = sigma [1 - 1.5 q^2 + 0.75 q^3] (q < 1), sigma/4 (2 - q)^3 (1 <= q < 2)
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    self.norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
                } else {
                    let t = 2.0 - q;
                    self.norm * 0.25 * t * t * t
                }
            }
        }
    }

    /// `scale` W(r) from F(r) already at hand: for the Wendland kernel
    /// W = F (1 - q/2) (2q + 1) (-h^2 / 5), a few operations instead of W's
    /// own (the shifting sums in the density pass); other kernels evaluate W.
    #[inline(always)]
    pub fn w_given_f(&self, r: f64, f: f64, scale: f64) -> f64 {
        match self.kind {
            KernelKind::Wendland => {
                // (1 - q/2)(2q + 1) (-h^2/5) = (h^2/5) (q^2 - 1.5 q - 1)
                let q = r * self.inv_h;
                f * ((q - 1.5) * q - 1.0) * (0.2 * self.h * self.h * scale)
            }
            KernelKind::CubicSpline => scale * self.w(r),
        }
    }

    /// [`Self::w_given_f`] at four distances at once (the Wendland kernel's
    /// form; for loops that have F, which the lanes have only for it).
    #[inline(always)]
    pub fn w_given_f_lanes(&self, r: f64x4, f: f64x4, scale: f64) -> f64x4 {
        let q = r * self.inv_h;
        f * ((q - f64x4::splat(1.5)) * q - f64x4::ONE) * (0.2 * self.h * self.h * scale)
    }

    /// The Wendland kernel's F without a branch, for loops that take several
    /// pairs at once (None for other kernels).
    pub fn wendland_f(&self) -> Option<WendlandF> {
        (self.kind == KernelKind::Wendland).then(|| WendlandF {
            c: -5.0 * self.norm * self.inv_h * self.inv_h,
            half_inv_h: 0.5 * self.inv_h,
        })
    }

    /// F(r) = (1/r) dW/dr (non-positive), so grad_a W_ab = F r_ab.
    #[inline]
    pub fn f(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let inv_h2 = self.inv_h * self.inv_h;
        match self.kind {
            // dW/dq = -5 sigma q (1 - q/2)^3, so F = -5 sigma (1 - q/2)^3 / h^2
            KernelKind::Wendland => {
                let t = 1.0 - 0.5 * q;
                -5.0 * self.norm * t * t * t * inv_h2
            }
            // dW/dq = sigma (-3q + 2.25 q^2) (q < 1), -0.75 sigma (2 - q)^2 (1 <= q < 2)
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    self.norm * (-3.0 + 2.25 * q) * inv_h2
                } else if q > 0.0 {
                    let t = 2.0 - q;
                    -0.75 * self.norm * t * t * inv_h2 / q
                } else {
                    0.0
                }
            }
        }
    }
}

/// The Wendland F(r) = -5 (sigma/h^2) (1 - q/2)^3 / h^2 as c t^3 with t = max(1 -
/// r/(2h), 0): zero from r = 2h on without a test, so that it compiles to
/// the same instructions for every lane of a vector.
#[derive(Debug, Clone, Copy)]
pub struct WendlandF {
    c: f64,
    half_inv_h: f64,
}

impl WendlandF {
    /// F at four distances at once.
    #[inline(always)]
    pub fn lanes(&self, r: f64x4) -> f64x4 {
        let t = (f64x4::ONE - r * self.half_inv_h).fast_max(f64x4::ZERO);
        t * t * t * self.c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn w_given_f_is_w() {
        for kind in [KernelKind::Wendland, KernelKind::CubicSpline] {
            let k = Kernel::new(kind, 0.013);
            for i in 0..=60 {
                let r = i as f64 * 0.0005;
                let (w, wf) = (k.w(r), k.w_given_f(r, k.f(r), 1.0));
                assert!(
                    (w - wf).abs() <= 1e-12 * k.w(0.0),
                    "{kind:?} r {r}: {w} {wf}"
                );
            }
        }
    }

    /// Integral of W over the plane by polar quadrature (midpoint rule in r).
    fn integral(k: &Kernel) -> f64 {
        let n = 20000;
        let dr = k.support() / n as f64;
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                2.0 * PI * r * k.w(r) * dr
            })
            .sum()
    }

    #[test]
    fn kernels_integrate_to_one() {
        for kind in [KernelKind::Wendland, KernelKind::CubicSpline] {
            for h in [0.013, 1.0, 2.6] {
                let k = Kernel::new(kind, h);
                let s = integral(&k);
                assert!((s - 1.0).abs() < 1e-6, "{kind:?} h={h}: integral {s}");
            }
        }
    }

    #[test]
    fn gradient_matches_finite_difference() {
        for kind in [KernelKind::Wendland, KernelKind::CubicSpline] {
            let k = Kernel::new(kind, 0.7);
            for i in 1..140 {
                let r = i as f64 * 0.01;
                let e = 1e-6;
                let dwdr = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                let f = k.f(r) * r;
                assert!(
                    (dwdr - f).abs() < 1e-6 * (1.0 + dwdr.abs()) / (k.h * k.h),
                    "{kind:?} r={r}: fd {dwdr} analytic {f}"
                );
            }
        }
    }

    /// Discrete partition of unity on a square lattice, self term included, against
    /// the lattice sums in shared/reference/sph-methods.md C.1 (computed there by quadrature).
    #[test]
    fn lattice_sums_match_reference_table() {
        let cases = [
            (KernelKind::Wendland, 1.3, 1.010473),
            (KernelKind::Wendland, 1.5, 1.005142),
            (KernelKind::Wendland, 2.0, 1.001206),
            (KernelKind::CubicSpline, 1.2, 0.999757),
            (KernelKind::CubicSpline, 1.5, 1.003440),
        ];
        for (kind, hdx, expect) in cases {
            let dx = 1.0;
            let k = Kernel::new(kind, hdx * dx);
            let mut s = 0.0;
            for i in -5..=5 {
                for j in -5..=5 {
                    let r = ((i * i + j * j) as f64).sqrt() * dx;
                    s += k.w(r) * dx * dx;
                }
            }
            assert!(
                (s - expect).abs() < 2e-6,
                "{kind:?} h/dx={hdx}: {s} vs {expect}"
            );
        }
    }

    /// The kernel gradient integrated against a linear field reproduces its gradient:
    /// -int x dW/dx dA = 1 (integration by parts), by 2D midpoint quadrature.
    #[test]
    fn gradient_first_moment_is_identity() {
        for kind in [KernelKind::Wendland, KernelKind::CubicSpline] {
            let k = Kernel::new(kind, 1.0);
            let n = 400;
            let d = 4.0 / n as f64;
            let mut m = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let x = -2.0 + (i as f64 + 0.5) * d;
                    let y = -2.0 + (j as f64 + 0.5) * d;
                    let r = (x * x + y * y).sqrt();
                    // grad W at the origin w.r.t. the neighbour offset: F(r) * (0 - x)
                    m += x * (k.f(r) * -x) * d * d;
                }
            }
            assert!((m - 1.0).abs() < 1e-3, "{kind:?}: {m}");
        }
    }

    /// The branch-free lanes form is `f` to round-off inside the support and
    /// exactly zero from 2h on; other kernels have none.
    #[test]
    fn wendland_lanes_match_f() {
        let k = Kernel::new(KernelKind::Wendland, 0.013);
        let lanes = k.wendland_f().unwrap();
        for i in 0..=120 {
            let r = [0.0, 0.25, 0.5, 0.75].map(|o| (i as f64 + o) * k.support() / 100.0);
            let got = lanes.lanes(f64x4::new(r)).to_array();
            for (r, got) in r.iter().zip(got) {
                let want = k.f(*r);
                assert!(
                    (got - want).abs() <= 1e-13 * want.abs(),
                    "r = {r}: {got} against {want}"
                );
                assert!(*r < k.support() || got == 0.0);
            }
        }
        assert!(Kernel::new(KernelKind::CubicSpline, 0.013)
            .wendland_f()
            .is_none());
    }
}
