//! The directions one light sees at one surface point, computed once per pixel and light and
//! shared by every model (twin of glsl/geometry.glsl).
use super::guards::{fired, safe_normalize, FRAME_R2_MIN};
use glam::DVec3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convention {
    /// Reproduces the exercise framework pixel for pixel.
    Seed,
    /// The physically sensible variant.
    Exact,
}

/// One light as a renderer sees it (BRDFs ignore it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lit {
    pub color: DVec3,
    /// Phong's per-light ambient intensity.
    pub ambient: DVec3,
}

impl Lit {
    pub const NONE: Lit = Lit { color: DVec3::ZERO, ambient: DVec3::ZERO };
}

/// The directions one light sees at one surface point.
#[derive(Clone, Copy, Debug)]
pub struct Geometry {
    /// Normalized normal (zero where the interpolated normal has no length).
    pub n: DVec3,
    /// Direction to the light, normalized (zero for a light at the point).
    pub l: DVec3,
    /// Direction to the eye, normalized.
    pub v: DVec3,
    /// The tangent frame (X, Y, N right-handed), see `tangent_frame`.
    pub x: DVec3,
    pub y: DVec3,
    /// The <L,N> weight: with the raw interpolated normal in the seed convention, with the
    /// normalized one in the exact convention.
    pub ln: f64,
    /// <L,N> and <V,N> with the normalized normal, each evaluated from the unnormalized
    /// vectors (the GPU's f32 twin keeps them accurate near 0, where the models are
    /// ill-conditioned).
    pub nl: f64,
    pub nv: f64,
}

impl Geometry {
    /// The geometry of a direction triple (point evaluations): cosines from the vectors, the
    /// tangent frame from N.
    pub fn from_directions(v: DVec3, l: DVec3, n: DVec3) -> Geometry {
        let (x, y) = tangent_frame(n);
        Geometry::with_frame(v, l, n, x, y)
    }
    /// The same with a given tangent frame (`eval --x --y`).
    pub fn with_frame(v: DVec3, l: DVec3, n: DVec3, x: DVec3, y: DVec3) -> Geometry {
        let nl = l.dot(n);
        Geometry { n, l, v, x, y, ln: nl, nl, nv: v.dot(n) }
    }
}

/// The half vector of a microfacet model and what it needs of it.
#[derive(Clone, Copy, Debug)]
pub struct Half {
    pub h: DVec3,
    /// <N,H>, and |N x H|^2 = 1 - <N,H>^2 without the cancellation as <N,H> -> 1.
    pub nh: f64,
    pub s2: f64,
    /// <V,H> = <L,H> = |L+V| / 2 for unit L and V: no cancellation as L -> -V (where
    /// 1 + <L,V> does), and the same value for both (reciprocal).
    pub vh: f64,
}

impl Geometry {
    /// Both directions in the upper hemisphere (<N,L> and <N,V> >= 0, as BRDF Explorer's
    /// files require) and neither zero (a light at the point: NORMALIZE_MIN_LEN fired): the
    /// half vector; None where the model returns 0.
    pub fn upper_half(&self) -> Option<Half> {
        if self.nl < 0.0 || self.nv < 0.0 || self.l == DVec3::ZERO || self.v == DVec3::ZERO {
            return None;
        }
        let h = safe_normalize(self.l + self.v);
        Some(Half { h, nh: self.n.dot(h), s2: self.n.cross(h).length_squared(), vh: 0.5 * (self.l + self.v).length() })
    }
}

/// The tangent frame of a unit normal: Frisvad's (2012) construction
/// X = (1 - x^2 a, -x y a, -x), Y = (-x y a, 1 - y^2 a, -y) with a = 1/(1+z). It is continuous
/// on the whole sphere but at N = -Z (a continuous tangent field must vanish somewhere: the
/// hairy-ball theorem) and gives BRDF Explorer's frame X = +x, Y = +y at N = +z. Below the
/// equator a is computed as (1-z)/(x^2+y^2), the same value without the cancellation in 1+z.
/// Within FRAME_R2_MIN of N = -Z the frame is X = +x, Y = -y.
pub fn tangent_frame(n: DVec3) -> (DVec3, DVec3) {
    let r2 = n.x * n.x + n.y * n.y;
    let a = if n.z >= 0.0 {
        1.0 / (1.0 + n.z)
    } else if r2 >= FRAME_R2_MIN.value {
        (1.0 - n.z) / r2
    } else {
        fired(&FRAME_R2_MIN);
        return (DVec3::X, DVec3::NEG_Y);
    };
    let b = -n.x * n.y * a;
    (DVec3::new(1.0 - n.x * n.x * a, b, -n.x), DVec3::new(b, 1.0 - n.y * n.y * a, -n.y))
}

/// A surface point as the G-buffer holds it.
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    pub position: DVec3,
    pub raw_normal: DVec3,
}

/// What a surface point sees independently of the lights, computed once per pixel (twin of
/// `View` in glsl/geometry.glsl).
#[derive(Clone, Copy, Debug)]
pub struct View {
    s: Surface,
    convention: Convention,
    n: DVec3,
    v: DVec3,
    x: DVec3,
    y: DVec3,
    nlen: f64,
    nv: f64,
}

impl Surface {
    pub fn view(&self, convention: Convention, eye: DVec3) -> View {
        let n = safe_normalize(self.raw_normal);
        let e = eye - self.position;
        let v = safe_normalize(e);
        let nlen = self.raw_normal.length();
        // Cosines are written from the unnormalized vectors, <eye - p, raw_n> / (|eye - p|
        // |raw_n|), because the f32 GPU twin evaluates that dot product in double-f32
        // (accuracy near 0); in f64 it is simply the same value.
        let nv = if n != DVec3::ZERO && v != DVec3::ZERO { e.dot(self.raw_normal) / (e.length() * nlen) } else { 0.0 };
        let (x, y) = tangent_frame(n);
        View { s: *self, convention, n, v, x, y, nlen, nv }
    }
}

impl View {
    /// The geometry of one light. <L, N_w> = <light - p, raw_n> / (|light - p| |raw_n|),
    /// without |raw_n| in the seed convention (its weight normal is the raw one). A normal
    /// too short to normalize or a light at the point lights nothing.
    pub fn light(&self, light: DVec3) -> Geometry {
        let d = light - self.s.position;
        let l = safe_normalize(d);
        let lit = self.n != DVec3::ZERO && l != DVec3::ZERO;
        let nl = if lit { d.dot(self.s.raw_normal) / (d.length() * self.nlen) } else { 0.0 };
        let ln = match self.convention {
            Convention::Seed if lit => d.dot(self.s.raw_normal) / d.length(),
            Convention::Seed => 0.0,
            Convention::Exact => nl,
        };
        Geometry { n: self.n, l, v: self.v, x: self.x, y: self.y, ln, nl, nv: self.nv }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::guards::{bit, take_fired};

    /// Orthonormal and right-handed everywhere, BRDF Explorer's frame at +z, continuous (a
    /// small step of N moves the frame by a comparably small step) but at the pole -z, where
    /// FRAME_R2_MIN fires.
    #[test]
    fn the_tangent_frame_is_orthonormal_right_handed_and_continuous() {
        assert_eq!(tangent_frame(DVec3::Z), (DVec3::X, DVec3::Y));
        let mut rng = crate::eval::Rng::new(5);
        for i in 0..100_000 {
            let mut n = rng.sphere();
            if i % 10 == 0 {
                n = DVec3::new(n.x * 1e-7, n.y * 1e-7, -1.0).normalize(); // near the pole
            }
            let (x, y) = tangent_frame(n);
            for (a, b) in [(x, y), (x, n), (y, n)] {
                assert!(a.dot(b).abs() < 1e-12, "{n}: not orthogonal");
            }
            assert!((x.length() - 1.0).abs() < 1e-12 && (y.length() - 1.0).abs() < 1e-12, "{n}");
            assert!((x.cross(y) - n).length() < 1e-12, "{n}: not right-handed");
            if n.z > -0.99 {
                let step = (n + DVec3::splat(1e-7)).normalize();
                let (x2, y2) = tangent_frame(step);
                assert!((x2 - x).length() < 1e-5 && (y2 - y).length() < 1e-5, "{n}: jumps");
            }
        }
        take_fired();
        assert_eq!(tangent_frame(DVec3::NEG_Z), (DVec3::X, DVec3::NEG_Y));
        assert_eq!(take_fired(), bit(&FRAME_R2_MIN));
    }
}
