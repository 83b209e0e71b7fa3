//! The rear wheel's road: the front wheel's, `L/v` later (docs/model.md §10.2).

use std::collections::VecDeque;

use crate::road::RoadStep;

/// The front road's last steps, and the rear road made from them.
///
/// With the delay `τ = (n + φ)·dt` (`n` whole steps, `0 ≤ φ < 1`), the rear wheel's step `k`
/// is the front's step `k − n` when `φ = 0`, sample for sample, and otherwise every stage
/// value, slope and end value is interpolated linearly between the front's steps `k − n` and
/// `k − n − 1` with the weights `1 − φ` and `φ`. Before the rear wheel reaches the road's
/// start (`k < n`), its road is flat.
pub struct DelayLine {
    n: usize,
    phi: f64,
    history: VecDeque<RoadStep>,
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
        let mut history = VecDeque::with_capacity(n + 3);
        history.extend(std::iter::repeat_n(RoadStep::default(), n + 1));
        DelayLine { n, phi, history }
    }

    /// The whole steps `n` and the fraction `φ` of the delay.
    pub fn steps(&self) -> (usize, f64) {
        (self.n, self.phi)
    }

    /// The rear wheel's road for the front's next steps `front`, into `rear`.
    pub fn fill(&mut self, front: &[RoadStep], rear: &mut [RoadStep]) {
        for (f, r) in front.iter().zip(rear.iter_mut()) {
            self.history.push_back(*f);
            let len = self.history.len();
            let now = self.history[len - 1 - self.n];
            *r = if self.phi == 0.0 {
                now
            } else {
                let before = self.history[len - 2 - self.n];
                let (a, b) = (1.0 - self.phi, self.phi);
                RoadStep {
                    z: std::array::from_fn(|i| a * now.z[i] + b * before.z[i]),
                    zd: std::array::from_fn(|i| a * now.zd[i] + b * before.zd[i]),
                    z_end: a * now.z_end + b * before.z_end,
                }
            };
            if len > self.n + 2 {
                self.history.pop_front();
            }
        }
    }
}
