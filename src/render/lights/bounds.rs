//! Bounds of a set of finite lights, and the importance of such a set at a receiving point
//! (Conty Estevez & Kulla 2018, "Importance Sampling of Many Lights with Adaptive Tree
//! Splitting", HPG; <https://doi.org/10.1145/3233305>): a box, an orientation cone (every
//! emitting normal lies within `theta_o` of `axis`, and each emits at most `theta_e` away
//! from its normal), and the total intensity `phi`.
//!
//! The importance is an upper-bound-flavoured estimate of the irradiance the set could give
//! at the point, `phi cos(theta') cos(theta_i') / d^2`, where theta' is the smallest angle
//! any emitter of the set could have to the point and theta_i' the smallest angle any of its
//! points could have to the receiver's normal. It is exactly zero only where no emitter of
//! the set can light the point (behind an opaque receiver, or outside every emission cone),
//! so a sampler that follows it never skips a light that contributes.

#[cfg(test)]
use super::LightCtx;
use crate::math::Frame;
use glam::Vec3;
use std::f32::consts::PI;

/// Bounds of one light or a cluster, in the form the build merges.
#[derive(Clone, Copy, Debug)]
pub struct LightBounds {
    pub lo: Vec3,
    pub hi: Vec3,
    /// Unit axis of the normal cone.
    pub axis: Vec3,
    /// Half-angle of the normal cone (radians, 0..=pi).
    pub theta_o: f32,
    /// How far from its normal an emitter emits (radians, 0..=pi/2).
    pub theta_e: f32,
    /// Intensity scale: W/sr at the emitter's normal (radiance x area for a surface, the
    /// intensity of a point or spot light), channel mean.
    pub phi: f32,
    /// Some emitter emits on both sides of its normal (the cone and its mirror image count).
    pub two_sided: bool,
}

impl LightBounds {
    pub fn union(&self, o: &LightBounds) -> LightBounds {
        if !(o.phi > 0.0) {
            return *self;
        }
        if !(self.phi > 0.0) {
            return *o;
        }
        let (axis, theta_o) = cone_union(self.axis, self.theta_o, o.axis, o.theta_o);
        LightBounds {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
            axis,
            theta_o,
            theta_e: self.theta_e.max(o.theta_e),
            phi: self.phi + o.phi,
            two_sided: self.two_sided || o.two_sided,
        }
    }

    pub fn centroid(&self) -> Vec3 {
        0.5 * (self.lo + self.hi)
    }

    /// The bounds in the compact form importance evaluation reads.
    pub fn compact(&self) -> NodeBounds {
        let (sin_o, cos_o) = self.theta_o.sin_cos();
        NodeBounds {
            center: self.centroid(),
            radius2: (0.5 * (self.hi - self.lo)).length_squared(),
            axis: self.axis,
            cos_o,
            sin_o: sin_o.max(0.0),
            cos_e: self.theta_e.cos(),
            phi: self.phi,
            two_sided: self.two_sided,
        }
    }

    /// The orientation measure M_Omega of the paper (the solid angle the cone can emit into,
    /// cosine-weighted at its rim), used by the build's cost.
    pub fn orientation_measure(&self) -> f32 {
        let (o, e) = (self.theta_o, self.theta_e);
        let w = (o + e).min(PI);
        let (sin_o, cos_o) = o.sin_cos();
        2.0 * PI * (1.0 - cos_o)
            + 0.5 * PI * (2.0 * w * sin_o - (o - 2.0 * w).cos() - 2.0 * o * sin_o + cos_o)
    }
}

/// The smallest cone holding two cones (axis, half-angle).
fn cone_union(a: Vec3, ta: f32, b: Vec3, tb: f32) -> (Vec3, f32) {
    // Let (a, ta) be the wider one.
    let (a, ta, b, tb) = if tb > ta {
        (b, tb, a, ta)
    } else {
        (a, ta, b, tb)
    };
    let td = a.dot(b).clamp(-1.0, 1.0).acos();
    if (td + tb).min(PI) <= ta {
        return (a, ta);
    }
    let to = 0.5 * (ta + td + tb);
    if to >= PI {
        return (a, PI);
    }
    // Rotate a toward b by to - ta.
    let rot = to - ta;
    let perp = b - a * a.dot(b);
    let perp = perp
        .try_normalize()
        .unwrap_or_else(|| Frame::from_normal(a).s);
    let axis = (a * rot.cos() + perp * rot.sin()).normalize();
    (axis, to)
}

/// cos(max(0, a - b)) from the cosines and sines of a and b (angles in 0..=pi).
#[cfg(test)]
#[inline]
fn cos_sub_clamped(cos_a: f32, sin_a: f32, cos_b: f32, sin_b: f32) -> f32 {
    if cos_a >= cos_b {
        1.0
    } else {
        cos_a * cos_b + sin_a * sin_b
    }
}

/// sin(max(0, a - b)).
#[cfg(test)]
#[inline]
fn sin_sub_clamped(cos_a: f32, sin_a: f32, cos_b: f32, sin_b: f32) -> f32 {
    if cos_a >= cos_b {
        0.0
    } else {
        sin_a * cos_b - cos_a * sin_b
    }
}

#[cfg(test)]
#[inline]
fn sin_from_cos(c: f32) -> f32 {
    (1.0 - c * c).max(0.0).sqrt()
}

/// What importance evaluation needs of a node: its bounding sphere and cone, precomputed.
#[derive(Clone, Copy, Debug, Default)]
pub struct NodeBounds {
    pub center: Vec3,
    /// Squared radius of the sphere around the box (half its diagonal).
    pub radius2: f32,
    pub axis: Vec3,
    pub cos_o: f32,
    pub sin_o: f32,
    pub cos_e: f32,
    pub phi: f32,
    pub two_sided: bool,
}

impl NodeBounds {
    /// The same bounds but for the power: then the importances of the two are in the ratio
    /// of their powers at every point (both zero together).
    pub fn same_shape(&self, o: &NodeBounds) -> bool {
        self.center == o.center
            && self.radius2 == o.radius2
            && self.axis == o.axis
            && self.cos_o == o.cos_o
            && self.sin_o == o.sin_o
            && self.cos_e == o.cos_e
            && self.two_sided == o.two_sided
    }

    /// Importance of the node at the receiving point (see the module doc). Finite, >= 0.
    /// The scalar reference: the tree evaluates siblings together (`bounds4`), whose lanes
    /// are tested against this bit for bit.
    #[cfg(test)]
    #[inline]
    pub fn importance(&self, ctx: &LightCtx) -> f32 {
        let d = self.center - ctx.p;
        let dist2 = d.length_squared();
        // Directions from the point into the bounding sphere lie within theta_b of `wi`.
        let (cos_b, sin_b) = if dist2 > self.radius2 {
            let sin2 = self.radius2 / dist2;
            ((1.0 - sin2).sqrt(), sin2.sqrt())
        } else {
            (-1.0, 0.0)
        };
        let wi = if dist2 > 0.0 { d / dist2.sqrt() } else { ctx.n };
        // Receiver: the smallest angle theta_i' any of those directions has to the normal;
        // an opaque receiver gets nothing from below its horizon.
        let mut cos_i = ctx.n.dot(wi);
        if ctx.transmits {
            cos_i = cos_i.abs();
        }
        let cos_ip = cos_sub_clamped(cos_i, sin_from_cos(cos_i), cos_b, sin_b);
        if !(cos_ip > 0.0) {
            return 0.0;
        }
        // Emitter: the smallest angle theta' between an emitting normal and the point.
        let mut cos_w = -self.axis.dot(wi);
        if self.two_sided {
            cos_w = cos_w.abs();
        }
        let sin_w = sin_from_cos(cos_w);
        let cos_x = cos_sub_clamped(cos_w, sin_w, self.cos_o, self.sin_o);
        let sin_x = sin_sub_clamped(cos_w, sin_w, self.cos_o, self.sin_o);
        let cos_p = cos_sub_clamped(cos_x, sin_x, cos_b, sin_b);
        if !(cos_p > self.cos_e) {
            return 0.0;
        }
        // Inside the sphere the distance to the cluster is not defined: clamp it to half the
        // radius (and away from zero for point lights).
        let d2 = dist2.max(0.25 * self.radius2).max(1e-20);
        let imp = self.phi * cos_p * cos_ip / d2;
        if imp.is_finite() {
            imp.max(0.0)
        } else {
            f32::MAX
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounds_at(p: Vec3, axis: Vec3, theta_o: f32, theta_e: f32) -> LightBounds {
        LightBounds {
            lo: p,
            hi: p,
            axis,
            theta_o,
            theta_e,
            phi: 1.0,
            two_sided: false,
        }
    }

    #[test]
    fn cone_union_holds_both_cones() {
        let cases = [
            (Vec3::Z, 0.0, Vec3::X, 0.0),
            (Vec3::Z, 0.3, -Vec3::Z, 0.2),
            (Vec3::Z, 1.0, Vec3::new(0.0, 1.0, 1.0).normalize(), 0.1),
            (Vec3::X, PI, Vec3::Y, 0.5),
        ];
        for (a, ta, b, tb) in cases {
            let (w, t) = cone_union(a, ta, b, tb);
            for (v, tv) in [(a, ta), (b, tb)] {
                let ang = w.dot(v).clamp(-1.0, 1.0).acos();
                assert!(
                    ang + tv <= t + 1e-4 || t >= PI,
                    "{a} {ta} {b} {tb} -> {w} {t}"
                );
            }
        }
    }

    #[test]
    fn importance_is_zero_only_where_nothing_can_arrive() {
        // A downward-facing emitter above the origin.
        let b = bounds_at(Vec3::new(0.0, 1.0, 0.0), -Vec3::Y, 0.0, 0.5 * PI).compact();
        let up = LightCtx {
            p: Vec3::ZERO,
            n: Vec3::Y,
            transmits: false,
        };
        assert!(b.importance(&up) > 0.0);
        // An opaque receiver facing away gets nothing; a transmissive one does.
        let down = LightCtx { n: -Vec3::Y, ..up };
        assert_eq!(b.importance(&down), 0.0);
        assert!(
            b.importance(&LightCtx {
                transmits: true,
                ..down
            }) > 0.0
        );
        // Above the emitter (behind its face) it gives nothing.
        let above = LightCtx {
            p: Vec3::new(0.0, 2.0, 0.0),
            ..up
        };
        assert_eq!(b.importance(&above), 0.0);
        // Falls off as 1/d^2.
        let far = LightCtx {
            p: Vec3::new(0.0, -1.0, 0.0),
            ..up
        };
        assert!((b.importance(&up) / b.importance(&far) - 4.0).abs() < 1e-4);
    }
}
