//! The integral of a function of direction over a cell of (cos theta, phi), dω = d(cos theta)
//! d(phi): 8 x 8 Gauss-Legendre, refined adaptively. A cell is halved along the axis where
//! halving changes the estimate most until that change is within the tolerance; a cell that
//! straddles the horizon is split there first (the samplers' densities drop to 0 at it).
//! Gauss-Legendre nodes can step over a lobe far narrower than the cell (a Beckmann m of
//! 1e-3 at normal incidence is 1e-6 wide in cos theta), so the caller passes hints, directions
//! where the function is large (drawn samples): a cell whose largest hint value times its area
//! is far above its estimate has a peak the nodes missed and is halved too, across the hints'
//! narrower spread. Hints only decide where to look closer, never the value in the limit.
use glam::DVec3;

/// Gauss-Legendre's 8 nodes on [-1, 1] (positive half) and their weights.
const NODES: [f64; 4] = [0.183_434_642_495_649_8, 0.525_532_409_916_329, 0.796_666_477_413_626_7, 0.960_289_856_497_536_3];
const WEIGHTS: [f64; 4] = [0.362_683_783_378_362, 0.313_706_645_877_887_3, 0.222_381_034_453_374_5, 0.101_228_536_290_376_3];

/// Halvings at most along one path (cells of 2^-30 of a bin's side and below stop).
const MAX_DEPTH: usize = 60;
/// Relative change below which a cell's estimate counts as converged.
const REL: f64 = 1e-7;
/// A peak the nodes missed: the largest hint value times the area exceeds the estimate by this.
const MISSED: f64 = 8.0;

/// A rectangle of (cos theta, phi).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    pub u: (f64, f64),
    pub phi: (f64, f64),
}

/// A direction where the function is large, by its cell coordinates, with the function's value.
#[derive(Clone, Copy, Debug)]
pub struct Hint {
    pub u: f64,
    pub phi: f64,
    pub value: f64,
}

impl Hint {
    pub fn new(d: DVec3, value: f64) -> Hint {
        Hint { u: d.z.clamp(-1.0, 1.0), phi: azimuth(d), value }
    }
}

/// phi in [0, 2 pi).
pub fn azimuth(d: DVec3) -> f64 {
    let p = d.y.atan2(d.x);
    let p = if p < 0.0 { p + std::f64::consts::TAU } else { p };
    // -0 + 2 pi rounds to 2 pi: the same direction as 0.
    if p >= std::f64::consts::TAU {
        0.0
    } else {
        p
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Axis {
    U,
    Phi,
}

impl Cell {
    pub fn area(&self) -> f64 {
        (self.u.1 - self.u.0) * (self.phi.1 - self.phi.0)
    }
    fn split(&self, axis: Axis, at: f64) -> (Cell, Cell) {
        match axis {
            Axis::U => (Cell { u: (self.u.0, at), ..*self }, Cell { u: (at, self.u.1), ..*self }),
            Axis::Phi => (Cell { phi: (self.phi.0, at), ..*self }, Cell { phi: (at, self.phi.1), ..*self }),
        }
    }
    fn halves(&self, axis: Axis) -> (Cell, Cell) {
        match axis {
            Axis::U => self.split(axis, 0.5 * (self.u.0 + self.u.1)),
            Axis::Phi => self.split(axis, 0.5 * (self.phi.0 + self.phi.1)),
        }
    }
    fn holds(&self, h: &Hint) -> bool {
        (self.u.0..=self.u.1).contains(&h.u) && (self.phi.0..=self.phi.1).contains(&h.phi)
    }
}

/// The 8 x 8 Gauss-Legendre estimate over a cell.
pub fn gauss_legendre(f: &dyn Fn(DVec3) -> f64, c: Cell) -> f64 {
    let (um, ur) = (0.5 * (c.u.0 + c.u.1), 0.5 * (c.u.1 - c.u.0));
    let (pm, pr) = (0.5 * (c.phi.0 + c.phi.1), 0.5 * (c.phi.1 - c.phi.0));
    let mut sum = 0.0;
    for (i, wu) in (0..8).map(|i| (i, WEIGHTS[i % 4])) {
        let u = um + ur * if i < 4 { NODES[i] } else { -NODES[i - 4] };
        let s = (1.0 - u * u).max(0.0).sqrt();
        for (j, wp) in (0..8).map(|j| (j, WEIGHTS[j % 4])) {
            let p = pm + pr * if j < 4 { NODES[j] } else { -NODES[j - 4] };
            sum += wu * wp * f(DVec3::new(s * p.cos(), s * p.sin(), u));
        }
    }
    sum * ur * pr
}

/// The integral of f over the cell, to `tol` absolute per refined cell (see the module).
pub fn integrate(f: &dyn Fn(DVec3) -> f64, c: Cell, hints: &[Hint], tol: f64) -> f64 {
    refine(f, c, gauss_legendre(f, c), hints, 0, tol)
}

fn refine(f: &dyn Fn(DVec3) -> f64, c: Cell, est: f64, hints: &[Hint], depth: usize, tol: f64) -> f64 {
    if c.u.0 < 0.0 && c.u.1 > 0.0 {
        return both(f, c.split(Axis::U, 0.0), hints, depth, tol);
    }
    let (ua, ub) = c.halves(Axis::U);
    let (pa, pb) = c.halves(Axis::Phi);
    let (iu, ip) = (gauss_legendre(f, ua) + gauss_legendre(f, ub), gauss_legendre(f, pa) + gauss_legendre(f, pb));
    let (eu, ep) = ((iu - est).abs(), (ip - est).abs());
    let fine = iu.abs().max(ip.abs());
    let peak = hints.iter().fold(0.0f64, |m, h| m.max(h.value)) * c.area();
    let missed = peak > MISSED * fine + tol;
    if depth >= MAX_DEPTH || (!missed && eu.max(ep) <= tol.max(REL * fine)) {
        return if eu >= ep { iu } else { ip };
    }
    let axis = if missed {
        hint_axis(c, hints)
    } else if eu >= ep {
        Axis::U
    } else {
        Axis::Phi
    };
    both(f, c.halves(axis), hints, depth, tol)
}

fn both(f: &dyn Fn(DVec3) -> f64, (a, b): (Cell, Cell), hints: &[Hint], depth: usize, tol: f64) -> f64 {
    let inside = |c: &Cell| hints.iter().filter(|h| c.holds(h)).copied().collect::<Vec<_>>();
    refine(f, a, gauss_legendre(f, a), &inside(&a), depth + 1, tol) + refine(f, b, gauss_legendre(f, b), &inside(&b), depth + 1, tol)
}

/// Where to halve a cell with a missed peak: across the hints' narrower spread (a lobe at the
/// pole is thin in cos theta and spans every phi), else across the angularly longer side.
fn hint_axis(c: Cell, hints: &[Hint]) -> Axis {
    let spread = |g: fn(&Hint) -> f64, (lo, hi): (f64, f64)| {
        let (a, b) = hints.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), h| (a.min(g(h)), b.max(g(h))));
        if hints.len() < 2 {
            0.0
        } else {
            (b - a) / (hi - lo)
        }
    };
    let (su, sp) = (spread(|h| h.u, c.u), spread(|h| h.phi, c.phi));
    if su.max(sp) >= 0.25 {
        return if su <= sp { Axis::U } else { Axis::Phi };
    }
    let theta = c.u.0.clamp(-1.0, 1.0).acos() - c.u.1.clamp(-1.0, 1.0).acos();
    let sin_max = if c.u.0 < 0.0 && c.u.1 > 0.0 { 1.0 } else { (1.0 - c.u.0.abs().min(c.u.1.abs()).powi(2)).sqrt() };
    if theta >= (c.phi.1 - c.phi.0) * sin_max {
        Axis::U
    } else {
        Axis::Phi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sphere_and_a_narrow_lobe_at_the_pole_integrate() {
        let whole = Cell { u: (-1.0, 1.0), phi: (0.0, std::f64::consts::TAU) };
        let one = integrate(&|_| 1.0, whole, &[], 1e-12);
        assert!((one / (4.0 * std::f64::consts::PI) - 1.0).abs() < 1e-12);
        // exp(-(1 - u) / w) / (2 pi w) about the pole integrates to 1 - exp(-2/w) ~ 1.
        let w = 1e-6;
        let f = move |d: DVec3| (-(1.0 - d.z) / w).exp() / (std::f64::consts::TAU * w);
        let top = Cell { u: (0.96, 1.0), phi: (0.0, 0.0628) };
        let hints = [
            Hint { u: 1.0 - w, phi: 0.03, value: f(crate::eval::dir(1.0 - w, 0.03)) },
            Hint { u: 1.0 - 2.0 * w, phi: 0.01, value: f(crate::eval::dir(1.0 - 2.0 * w, 0.01)) },
        ];
        let got = integrate(&f, top, &hints, 1e-12) * std::f64::consts::TAU / 0.0628;
        assert!((got - 1.0).abs() < 1e-6, "{got}");
    }
}
