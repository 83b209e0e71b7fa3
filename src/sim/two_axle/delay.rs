//! The rear wheel's road: the front wheel's, `L/v` later (docs/model.md §10.2).

use crate::road::RoadStep;

/// The front road's last steps, and the rear road made from them.
///
/// With the delay `τ = (n + φ)·dt` (`n` whole steps, `0 ≤ φ < 1`), the rear wheel's step `k`
/// is the front's step `k − n` when `φ = 0`, sample for sample, and otherwise every stage
/// value, slope and end value is interpolated linearly between the front's steps `k − n` and
/// `k − n − 1` with the weights `1 − φ` and `φ`. Before the rear wheel reaches the road's
/// start (`k < n`), its road is flat.
///
/// The steps are held in a ring of a power-of-two length of at least `n + 2`: the sequence
/// `n + 1` flat steps, then the front's steps, has its entry `i` at `i mod len`, so the
/// rear's step `k` reads the entries `k` and `k + 1`, and the front's step `k` is written at
/// `k + n + 1`.
pub struct DelayLine {
    n: usize,
    phi: f64,
    ring: Vec<RoadStep>,
    /// The front steps taken so far.
    k: usize,
}

impl DelayLine {
    /// A delay of `delay_s` at the step `dt`.
    pub fn new(delay_s: f64, dt: f64) -> Self {
        let d = delay_s / dt;
        // A delay a whole number of steps up to rounding is that number.
        let nearest = d.round();
        let (n, phi) = if (d - nearest).abs() <= 1e-9 * d.max(1.0) {
            (nearest as usize, 0.0)
        } else {
            (d.floor() as usize, d - d.floor())
        };
        let ring = vec![RoadStep::default(); (n + 2).next_power_of_two()];
        DelayLine { n, phi, ring, k: 0 }
    }

    /// The whole steps `n` and the fraction `φ` of the delay.
    pub fn steps(&self) -> (usize, f64) {
        (self.n, self.phi)
    }

    /// The rear wheel's road for the front's next steps `front`, into `rear`.
    pub fn fill(&mut self, front: &[RoadStep], rear: &mut [RoadStep]) {
        let mask = self.ring.len() - 1;
        let (a, b) = (1.0 - self.phi, self.phi);
        for (f, r) in front.iter().zip(rear.iter_mut()) {
            let k = self.k;
            self.ring[(k + self.n + 1) & mask] = *f;
            let now = self.ring[(k + 1) & mask];
            *r = if self.phi == 0.0 {
                now
            } else {
                let before = self.ring[k & mask];
                RoadStep {
                    z: std::array::from_fn(|i| a * now.z[i] + b * before.z[i]),
                    zd: std::array::from_fn(|i| a * now.zd[i] + b * before.zd[i]),
                    z_end: a * now.z_end + b * before.z_end,
                }
            };
            self.k = k + 1;
        }
    }
}
