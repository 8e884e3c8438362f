//! Density diffusion (delta-SPH), added to the continuity equation:
//!     d rho_a/dt += delta h c0 sum_b psi_ab . grad_a W_ab V_b,   V_b = m_b / rho_b
//! Molteni & Colagrossi (2009): psi_ab = 2 (rho_a - rho_b) r_ab / (r^2 + eta^2).
//! Fourtakas et al. (2019) subtract the hydrostatic density difference
//!     rho^H_ab = rho0 [(1 + rho0 g.r_ab / B)^(1/gamma) - 1]
//! so that a still, stratified column is an equilibrium of the term.
//! Antuono et al. (2010, CPC 181:532) subtract the renormalised gradients instead:
//!     psi_ab = 2 (rho_a - rho_b) r_ab / r^2 - (<grad rho>_a + <grad rho>_b)
//!     <grad rho>_a = L_a sum_b (rho_b - rho_a) grad_a W_ab V_b,
//!     L_a = [ sum_b (r_b - r_a) (x) grad_a W_ab V_b ]^-1
//! which vanishes for any linear density field. Applied between fluid particles
//! of one phase only.

use crate::particles::Vec2;
use wide::f64x4;

/// Both shares of the [`molteni`] term of one pair (a from b, b from a), with
/// the hydrostatic parts `drho_h_ab` (at r_ab) and `drho_h_ba` (at r_ba = -r_ab):
/// r_ab . grad W_ab is even in a <-> b, so one division serves both,
///     m_b / ((r^2 + eta^2) rho_b) = m_b rho_a / ((r^2 + eta^2) rho_a rho_b).
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn molteni_pair(
    delta_h_c0: f64,
    rho_a: f64,
    rho_b: f64,
    drho_h_ab: f64,
    drho_h_ba: f64,
    m_a: f64,
    m_b: f64,
    r_ab: &Vec2,
    grad: &Vec2,
    eta2: f64,
) -> (f64, f64) {
    let r2 = r_ab.norm_squared();
    let k = 2.0 * delta_h_c0 * r_ab.dot(grad) / ((r2 + eta2) * rho_a * rho_b);
    (
        k * (rho_a - rho_b - drho_h_ab) * m_b * rho_a,
        k * (rho_b - rho_a - drho_h_ba) * m_a * rho_b,
    )
}

/// Molteni & Colagrossi pair term; `drho_h` is the hydrostatic part to remove
/// (0 for the plain form): rho_a - rho_b - drho_h.
#[inline]
pub fn molteni(
    delta_h_c0: f64,
    rho_a: f64,
    rho_b: f64,
    drho_h: f64,
    m_b: f64,
    r_ab: &Vec2,
    grad: &Vec2,
    eta2: f64,
) -> f64 {
    let r2 = r_ab.norm_squared();
    2.0 * delta_h_c0 * (rho_a - rho_b - drho_h) * r_ab.dot(grad) * m_b / ((r2 + eta2) * rho_b)
}

/// Hydrostatic density difference rho^H_a - rho^H_b for the Fourtakas form, from the
/// Tait law with pressure rho0 g_depth: with g pointing down, a lower particle is denser.
/// Hydrostatics gives p_a - p_b = rho0 g . r_ab, and the Tait law inverted about
/// rho0 gives rho0 [(1 + e)^(1/gamma) - 1], e = rho0 g . r_ab / B.
#[derive(Debug, Clone, Copy)]
pub struct Hydrostatic {
    rho0: f64,
    rho0_over_b: f64,
    gamma: f64,
    /// Coefficients of the binomial series of (1 + e)^k - 1, k = 1/gamma:
    /// k e + k(k-1)/2 e^2 + k(k-1)(k-2)/6 e^3, computed once (two divisions per
    /// pair were a tenth of the pair's time).
    c: [f64; 3],
}

impl Hydrostatic {
    /// `rho0_over_b` = rho0 / B of the Tait law.
    pub fn new(rho0: f64, gamma: f64, rho0_over_b: f64) -> Self {
        let k = 1.0 / gamma;
        let c2 = k * (k - 1.0) / 2.0;
        Hydrostatic {
            rho0,
            rho0_over_b,
            gamma,
            c: [k, c2, c2 * (k - 2.0) / 3.0],
        }
    }

    /// rho^H_a - rho^H_b for `g_dot_rab` = g . (r_a - r_b).
    #[inline(always)]
    pub fn difference(&self, g_dot_rab: f64) -> f64 {
        let e = self.rho0_over_b * g_dot_rab;
        if e.abs() < 1e-3 {
            // Within a kernel support e is of order g 2h / c0^2 ~ 1e-5: the series
            // to e^3 is exact to 1e-12 of the term, and spares a pow per pair
            // (pow was a fifth of the dam break's step).
            let c = &self.c;
            self.rho0 * e * (c[0] + e * (c[1] + e * c[2]))
        } else {
            self.rho0 * ((1.0 + e).max(1e-6).powf(1.0 / self.gamma) - 1.0)
        }
    }

    /// [`Self::both_ways`] for four pairs at once by the series alone, with
    /// the bits of the lanes whose e = rho0 g . r_ab / B lies in the series' range (where
    /// it equals `both_ways`).
    #[inline(always)]
    pub fn both_ways_lanes(&self, g_dot_rab: f64x4) -> (f64x4, f64x4, u32) {
        let e = g_dot_rab * self.rho0_over_b;
        let c = &self.c;
        let odd = e * (e * e * c[2] + c[0]) * self.rho0;
        let even = e * e * c[1] * self.rho0;
        let in_range = e.abs().simd_lt(f64x4::splat(1e-3)).to_bitmask();
        (even + odd, even - odd, in_range)
    }

    /// The differences of a pair both ways, at g . r_ab and at g . r_ba =
    /// -g . r_ab, from one evaluation of the series: its odd part changes
    /// sign and its even part does not. Against two calls of
    /// [`Self::difference`] it saves 4 % of the dam break's instructions per
    /// step (6 % with the Verlet scheme; callgrind counts).
    #[inline(always)]
    pub fn both_ways(&self, g_dot_rab: f64) -> (f64, f64) {
        let e = self.rho0_over_b * g_dot_rab;
        if e.abs() < 1e-3 {
            let c = &self.c;
            let odd = self.rho0 * e * (c[0] + e * e * c[2]);
            let even = self.rho0 * e * e * c[1];
            (even + odd, even - odd)
        } else {
            (self.difference(g_dot_rab), self.difference(-g_dot_rab))
        }
    }
}

/// The Antuono correction of one pair: -(g_a + g_b) . grad_a W_ab V_b, times delta h c0.
#[inline]
pub fn antuono_correction(
    delta_h_c0: f64,
    g_a: &Vec2,
    g_b: &Vec2,
    m_b: f64,
    rho_b: f64,
    grad: &Vec2,
) -> f64 {
    -delta_h_c0 * (g_a + g_b).dot(grad) * (m_b / rho_b)
}

/// One pair's contributions to the renormalisation matrix sum_b (r_b - r_a) (x) grad W V_b
/// (returned as [m00, m01, m10, m11]) and to sum_b (rho_b - rho_a) grad W V_b.
#[inline]
pub fn gradient_pair(
    rho_a: f64,
    rho_b: f64,
    m_b: f64,
    r_ab: &Vec2,
    grad: &Vec2,
) -> ([f64; 4], Vec2) {
    let v_b = m_b / rho_b;
    let d = -r_ab; // r_b - r_a
    (
        [
            d.x * grad.x * v_b,
            d.x * grad.y * v_b,
            d.y * grad.x * v_b,
            d.y * grad.y * v_b,
        ],
        grad * ((rho_b - rho_a) * v_b),
    )
}

/// <grad rho>_a = L_a g from the summed matrix M and vector g. Where M is near
/// singular (a particle with few neighbours, at the free surface), the plain
/// sum is used: det(M) is 1 in a full support.
#[inline]
pub fn renormalised_gradient(m: [f64; 4], g: Vec2) -> Vec2 {
    // The gradient is L g with L = M^-1, M_ij = sum d_i grad_j V: (M^T)^-1 applies to g
    // as sum_j (rho_b - rho_a) grad_j = sum_i M_ij G_i for a linear field G.
    let det = m[0] * m[3] - m[1] * m[2];
    if det.abs() < 0.1 {
        return g;
    }
    // Solve M^T G = g.
    let (a, b, c, d) = (m[0], m[2], m[1], m[3]);
    Vec2::new(d * g.x - b * g.y, -c * g.x + a * g.y) / det
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{Kernel, KernelKind};

    /// The pair form gives both particles' [`molteni`] terms.
    #[test]
    fn molteni_pair_matches_both_sides() {
        let (r, grad) = (Vec2::new(0.011, -0.004), Vec2::new(-3.1, 1.2));
        let (ra, rb, ma, mb) = (1003.0, 998.5, 0.1, 0.12);
        let (ha, hb) = (0.7, -0.69);
        let (da, db) = molteni_pair(2.5, ra, rb, ha, hb, ma, mb, &r, &grad, 1e-6);
        let a = molteni(2.5, ra, rb, ha, mb, &r, &grad, 1e-6);
        let b = molteni(2.5, rb, ra, hb, ma, &-r, &-grad, 1e-6);
        assert!((da / a - 1.0).abs() < 1e-13 && (db / b - 1.0).abs() < 1e-13);
        assert!(a.abs() > 1e-3 && b.abs() > 1e-3);
    }

    /// On a lattice, the renormalised gradient of a linear field is exact.
    /// The series form of the hydrostatic difference against the pow form.
    #[test]
    fn hydrostatic_difference_series_matches_pow() {
        let (rho0, gamma) = (1000.0, 7.0);
        for e in [1e-7f64, -3e-6, 2e-5, -1e-4, 5e-4, -9.9e-4] {
            // expm1/ln_1p: free of the cancellation in pow(1 + e) - 1.
            let exact = rho0 * (e.ln_1p() / gamma).exp_m1();
            let series = Hydrostatic::new(rho0, gamma, 1.0).difference(e);
            assert!(
                (series / exact - 1.0).abs() < 1e-9,
                "e = {e}: {series} vs {exact}"
            );
        }
        // Beyond the series' range the pow form is used.
        let e: f64 = 0.5;
        let exact = rho0 * ((1.0 + e).powf(1.0 / gamma) - 1.0);
        assert_eq!(Hydrostatic::new(rho0, gamma, 1.0).difference(e), exact);
    }

    /// Both ways at once agrees with two one-way differences, in and beyond
    /// the series' range.
    #[test]
    fn hydrostatic_both_ways_matches_each_way() {
        let h = Hydrostatic::new(1000.0, 7.0, 1.0);
        for e in [1e-7f64, -3e-6, 2e-5, -1e-4, 5e-4, -9.9e-4, 0.5, -0.3] {
            let (ab, ba) = h.both_ways(e);
            let (x_ab, x_ba) = (h.difference(e), h.difference(-e));
            assert!(
                (ab - x_ab).abs() <= 1e-14 * x_ab.abs() && (ba - x_ba).abs() <= 1e-14 * x_ba.abs(),
                "e = {e}: ({ab}, {ba}) vs ({x_ab}, {x_ba})"
            );
        }
    }

    /// Four lanes at once agree with `both_ways` where the series holds, and
    /// flag the lanes beyond its range.
    #[test]
    fn hydrostatic_lanes_match_both_ways() {
        let h = Hydrostatic::new(1000.0, 7.0, 1.0);
        let e = [2e-5, -9.9e-4, 0.5, -3e-6];
        let (ab, ba, in_range) = h.both_ways_lanes(f64x4::new(e));
        let (ab, ba) = (ab.to_array(), ba.to_array());
        assert_eq!(in_range, 0b1011);
        for l in [0, 1, 3] {
            let (x_ab, x_ba) = h.both_ways(e[l]);
            assert!((ab[l] - x_ab).abs() <= 1e-14 * x_ab.abs(), "lane {l}");
            assert!((ba[l] - x_ba).abs() <= 1e-14 * x_ba.abs(), "lane {l}");
        }
    }

    #[test]
    fn renormalised_gradient_is_exact_for_linear_fields() {
        let dx = 0.1;
        let k = Kernel::new(KernelKind::Wendland, 1.3 * dx);
        let field = |p: &Vec2| 1000.0 + 3.0 * p.x - 7.0 * p.y;
        // A slightly sheared lattice, so the plain sum is not exact by symmetry.
        let pts: Vec<Vec2> = (-4..=4)
            .flat_map(|i| {
                (-4..=4)
                    .map(move |j| Vec2::new(i as f64 * dx + 0.02 * j as f64 * dx, j as f64 * dx))
            })
            .collect();
        let a = Vec2::new(0.0, 0.0);
        let (mut m, mut g) = ([0.0; 4], Vec2::zeros());
        for b in &pts {
            let r_ab = a - b;
            let r = r_ab.norm();
            if r == 0.0 || r >= k.support() {
                continue;
            }
            let (dm, dg) = gradient_pair(
                field(&a),
                field(b),
                1000.0 * dx * dx,
                &r_ab,
                &(r_ab * k.f(r)),
            );
            for q in 0..4 {
                m[q] += dm[q];
            }
            g += dg;
        }
        let grad = renormalised_gradient(m, g);
        assert!((grad - Vec2::new(3.0, -7.0)).norm() < 1e-9, "{grad:?}");
    }
}
