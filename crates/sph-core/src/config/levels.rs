//! Variable resolution: the levels of particle spacing and the zones that
//! set them (`[resolution]` `levels` and `[[resolution.zone]]`).

use super::{finite, Case, CaseError, DensityDiffusion, PairLoop, Scheme, Shifting};
use serde::{Deserialize, Serialize};

/// The most levels a case may have: spacings dx, 2 dx, 4 dx, 8 dx.
pub const MAX_LEVELS: u8 = 4;

/// A zone where the particles are of `level` or finer (level 0 is the
/// finest, spacing `resolution.dx`; level l has 2^l dx): a box, or a band
/// within a distance of the body's surface. Outside every zone the particles
/// are of the coarsest level.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Zone {
    pub level: u8,
    /// [x0, x1, y0, y1] (m), where the body starts if the zone follows it.
    #[serde(rename = "box", default, skip_serializing_if = "Option::is_none")]
    pub bounds: Option<[f64; 4]>,
    /// Instead of a box: the water within this distance (m) of the body's
    /// surface, a band that moves and turns with the body.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<f64>,
    /// The box moves with the body (its keel's displacement; needs
    /// `resolution.adapt`, so that the water it passes changes level).
    #[serde(default)]
    pub follow_body: bool,
}

impl Zone {
    /// The box moved by `shift` if the zone follows the body (none for a
    /// band).
    pub fn moved(&self, [sx, sy]: [f64; 2]) -> Option<[f64; 4]> {
        let b = self.bounds?;
        Some(if self.follow_body {
            [b[0] + sx, b[1] + sx, b[2] + sy, b[3] + sy]
        } else {
            b
        })
    }

    /// Whether the zone moves with the body: a band, or a box that follows.
    pub fn moves(&self) -> bool {
        self.follow_body || self.band.is_some()
    }
}

impl Case {
    /// Whether the case has more than one resolution level.
    pub fn has_levels(&self) -> bool {
        self.resolution.levels > 1
    }

    /// The resolution levels and their zones: the levels in range, each
    /// zone a finite box of a finer level than the background, and only
    /// the physics the variable-resolution pass carries so far (the keys of
    /// anything else named).
    pub(super) fn validate_levels(&self) -> Result<(), CaseError> {
        let r = &self.resolution;
        if !(1..=MAX_LEVELS).contains(&r.levels) {
            return Err(CaseError::new(
                "resolution.levels",
                format!("must be 1 to {MAX_LEVELS}, got {}", r.levels),
            ));
        }
        for (i, z) in r.zone.iter().enumerate() {
            let key = format!("resolution.zone[{i}]");
            if r.levels == 1 {
                return Err(CaseError::new(
                    key,
                    "a zone needs resolution.levels of 2 or more",
                ));
            }
            if z.level + 1 >= r.levels {
                return Err(CaseError::new(
                    format!("{key}.level"),
                    format!(
                        "must be finer than the background's level {} (0 to {}), got {}",
                        r.levels - 1,
                        r.levels - 2,
                        z.level
                    ),
                ));
            }
            match (z.bounds, z.band) {
                (Some(b), None) => finite(&format!("{key}.box"), &b)?,
                (None, Some(d)) => {
                    if !(d.is_finite() && d > 0.0) {
                        return Err(CaseError::new(
                            format!("{key}.band"),
                            format!("must be a positive distance from the body (m), got {d}"),
                        ));
                    }
                    if self.body.is_none() {
                        return Err(CaseError::new(
                            format!("{key}.band"),
                            "a band lies about the body, but the case has no [body]",
                        ));
                    }
                    if z.follow_body {
                        return Err(CaseError::new(
                            format!("{key}.follow_body"),
                            "is for a box: a band always moves with the body",
                        ));
                    }
                    if !r.adapt {
                        return Err(CaseError::new(
                            format!("{key}.band"),
                            "a band moves with the body: it needs resolution.adapt = true, so that the water it passes changes level",
                        ));
                    }
                }
                (Some(_), Some(_)) => {
                    return Err(CaseError::new(
                        key,
                        "give either box = [x0, x1, y0, y1] or band = a distance from the body (m), not both",
                    ))
                }
                (None, None) => {
                    return Err(CaseError::new(
                        key,
                        "needs box = [x0, x1, y0, y1] or band = a distance from the body (m)",
                    ))
                }
            }
            if z.follow_body && self.body.is_none() {
                return Err(CaseError::new(
                    format!("{key}.follow_body"),
                    "the zone follows the body, but the case has no [body]",
                ));
            }
            if z.follow_body && !r.adapt {
                return Err(CaseError::new(
                    format!("{key}.follow_body"),
                    "a zone that moves needs resolution.adapt = true, so that the water it passes changes level",
                ));
            }
            if let Some(b) = z.bounds {
                if b[1] <= b[0] || b[3] <= b[2] {
                    return Err(CaseError::new(
                        format!("{key}.box"),
                        format!("must be [x0, x1, y0, y1] with x0 < x1 and y0 < y1, got {b:?}"),
                    ));
                }
            }
        }
        if r.levels == 1 {
            if r.adapt {
                return Err(CaseError::new(
                    "resolution.adapt",
                    "changes particles between levels: it needs resolution.levels of 2 or more",
                ));
            }
            return Ok(());
        }
        if !(r.transition.is_finite() && r.transition > 0.0) {
            return Err(CaseError::new(
                "resolution.transition",
                format!("must be a positive number, got {}", r.transition),
            ));
        }
        // What variable resolution carries so far: the single-phase terms
        // (classic or Riemann, with or without shifting) in the symplectic
        // scheme, on one process.
        let refuse = |key: &str, what: String| {
            Err(CaseError::new(
                key,
                format!("{what}: not supported with resolution.levels > 1 yet"),
            ))
        };
        if self.air.as_ref().is_some_and(|a| a.enabled) {
            return refuse("air", "a two-phase run".into());
        }
        // Shifting's sums with levels ride along in the half pass, which
        // takes each pair's own smoothing; the gathered sums have one h.
        if self.physics.shifting != Shifting::None && r.pair_loop == PairLoop::Gather {
            return refuse(
                "resolution.pair_loop",
                "\"gather\" with physics.shifting".into(),
            );
        }
        if self.physics.density_diffusion == DensityDiffusion::Antuono {
            return refuse("physics.density_diffusion", "\"antuono\"".into());
        }
        if self.time.scheme != Scheme::Symplectic {
            return refuse("time.scheme", format!("{:?}", self.time.scheme));
        }
        Ok(())
    }
}
