//! The predictor of the fused symplectic scheme (`time.scheme =
//! "symplectic_fused"`, `solver`).
//!
//! The scheme takes the forces and the density rate from one neighbour pass
//! at the half step, x^{n+1/2}, and advances v and rho by the midpoint rule,
//! v^{n+1} = v^n + dt a^{n+1/2}, rho^{n+1} = rho^n + dt D^{n+1/2}. The pass
//! needs v and rho at the half step before it has their rates there, so they
//! are predicted, f^{n+1/2} = f^n + dt/2 r(t^n + dt/4), with the rate r at
//! the middle of the half step extrapolated linearly from the last two passes,
//! r_1 (at t^n - dt/2) and r_2 (a step before), at a constant step:
//!     r(t^n + dt/4) = r_1 + W (r_1 - r_2),   W = 3/4.
//! W stays 3/4 when the step changes. Any W makes the predictor off by
//! O(dt^2), so the step stays second order; W is there for stability
//! (below), and the ratio of the steps would wreck it: a step shortened to
//! land on an output time, followed by a whole one, put W at 250 and blew
//! up the wedge at its first frame. At the first step r_2 = r_1.
//!
//! Why two rates and not the plain predictor f^n + dt/2 r_1: for the acoustic
//! pair, rho' = omega v and v' = -omega rho, the plain one amplifies every
//! mode (by 0.19 % a step at omega dt = 0.28, the fastest SPH mode at
//! cfl = 0.25 with the Wendland kernel), so a still tank would rely on the
//! diffusion to stay still; the extrapolated one damps them (0.19 % a step
//! there, 3.4e-5 at omega dt = 0.1) and is stable up to omega dt = 0.75 (the
//! tests below). Either predictor is off by O(dt^2), so the step stays
//! second order. On a dissipation, a real rate -mu, the extrapolated
//! predictor is stable only to mu dt = 0.58 (Euler to 2), so only the
//! acoustic pair is predicted: the continuity takes the predicted velocity
//! and the pressure the predicted density, while the viscous and Riemann
//! dissipation keep v^n and the density diffusion rho^n.

use std::ops::{Add, Mul, Sub};

/// The extrapolation's weight.
pub const W: f64 = 0.75;

/// The half-step increment dt/2 (r_1 + W (r_1 - r_2)) of a quantity whose
/// last two rates are `r1` and `r2`.
#[inline(always)]
pub fn half_step<T>(r1: T, r2: T, dt: f64) -> T
where
    T: Copy + Add<Output = T> + Sub<Output = T> + Mul<f64, Output = T>,
{
    (r1 + (r1 - r2) * W) * (0.5 * dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fused step on the acoustic pair rho' = omega v, v' = -omega rho
    /// (unit omega), from (1, 0): (rho, v) after `steps` steps, step k of
    /// `dt(k)`, with the extrapolated predictor or (`extrapolate` false) the
    /// plain one.
    fn oscillate_by(dt: impl Fn(usize) -> f64, steps: usize, extrapolate: bool) -> (f64, f64) {
        let (mut y, mut u) = (1.0, 0.0);
        // The rates at t = 0 stand in for both older passes, as in the solver.
        let (mut dy, mut du) = (u, -y);
        let (mut dy2, mut du2) = (dy, du);
        for k in 0..steps {
            let dt = dt(k);
            if !extrapolate {
                (dy2, du2) = (dy, du);
            }
            let y_h = y + half_step(dy, dy2, dt);
            let u_h = u + half_step(du, du2, dt);
            (dy2, du2) = (dy, du);
            (dy, du) = (u_h, -y_h);
            y += dt * dy;
            u += dt * du;
        }
        (y, u)
    }

    /// The same at a constant step.
    fn oscillate(dt: f64, steps: usize, extrapolate: bool) -> (f64, f64) {
        oscillate_by(|_| dt, steps, extrapolate)
    }

    #[test]
    fn the_extrapolated_predictor_damps_the_fastest_modes_and_the_plain_one_grows_them() {
        // omega dt = 0.28: the fastest mode of the Wendland kernel's SPH
        // gradient at cfl = 0.25; 0.7: near the limit of stability.
        for wdt in [0.1, 0.28, 0.7] {
            let (y, u) = oscillate(wdt, 20_000, true);
            let amp = (y * y + u * u).sqrt();
            assert!(amp < 1.0, "omega dt {wdt}: amplitude {amp} grew");
        }
        let (y, u) = oscillate(0.28, 20_000, false);
        let amp = (y * y + u * u).sqrt();
        assert!(amp > 1e10, "the plain predictor grew only to {amp}");
        // Beyond omega dt = 0.75 the extrapolated one is unstable too.
        let (y, u) = oscillate(0.8, 2_000, true);
        assert!((y * y + u * u).sqrt() > 1e3);
    }

    #[test]
    fn the_fused_step_is_second_order() {
        // The phase and amplitude error at t = 10 falls by 4 per halving of dt.
        let err = |dt: f64| {
            let (y, u) = oscillate(dt, (10.0 / dt).round() as usize, true);
            ((y - 10f64.cos()).powi(2) + (u + 10f64.sin()).powi(2)).sqrt()
        };
        let (e1, e2) = (err(0.02), err(0.01));
        let order = (e1 / e2).log2();
        assert!(
            (1.8..2.3).contains(&order),
            "order {order} ({e1:e}, {e2:e})"
        );
    }

    #[test]
    fn on_a_dissipation_the_predictor_is_stable_only_to_mu_dt_0_58() {
        // y' = -mu y predicted as the acoustic pair is (unit dt).
        let decay = |mu: f64| {
            let mut y = 1.0f64;
            let (mut r1, mut r2) = (-mu, -mu);
            for _ in 0..2_000 {
                let y_h = y + half_step(r1, r2, 1.0);
                (r2, r1) = (r1, -mu * y_h);
                y += r1;
            }
            y.abs()
        };
        assert!(decay(0.55) < 1e-3);
        assert!(decay(0.7) > 1e3);
    }

    #[test]
    fn a_varying_step_keeps_it_stable() {
        // Steps shortened to 1e-4 of themselves every 50th (output times).
        let dt = |k: usize| if k % 50 == 49 { 0.28e-4 } else { 0.28 };
        let (y, u) = oscillate_by(dt, 20_000, true);
        assert!((y * y + u * u).sqrt() < 1.0);
    }
}
