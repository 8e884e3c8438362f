//! The pair terms of the WCSPH equations, one small module each.
//!
//! Conventions for every term: a is the particle being updated, b its neighbour,
//! r_ab = r_a - r_b, v_ab = v_a - v_b, and `grad` = grad_a W_ab = F(r) r_ab.
//! The functions are `#[inline]` so that the interaction pass fuses them into
//! one loop over neighbours.

pub mod continuity;
pub mod diffusion;
pub mod pressure;
pub mod riemann;
pub mod surface_tension;
pub mod viscosity;
pub mod xsph;
