//! What a group's replay needs, gathered while its blocks arrive (the road, and the heights
//! and forces of each run at each frame), and what follows from it once they all have: the
//! camera's height, the exaggeration, the road line.

use super::car;
use crate::method::sink::TraceRun;
use crate::output::rerun::FRAME_DT_S;
use crate::sim::TraceBlock;
use crate::vehicle::Vehicle;

/// A round factor (1, 1.5, 2, 3, 4, 5, 6 or 8 × 10ⁿ) at or below `x`, at least 1, at most 1000.
fn nice_scale(x: f64) -> f64 {
    if !x.is_finite() || x <= 1.0 {
        return 1.0;
    }
    let e = 10f64.powf(x.log10().floor());
    let m = x / e;
    let n = [8.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.5, 1.0]
        .into_iter()
        .find(|&n| m >= n)
        .unwrap_or(1.0);
    (n * e).min(1000.0)
}

/// What a group's replay needs, gathered while its blocks arrive: the road samples and the
/// sprung and unsprung heights of each run at each frame.
pub(in crate::output::rerun) struct Replay {
    pub(super) road_t: Vec<f64>,
    pub(super) road_z: Vec<f64>,
    pub(super) frame_t: Vec<f64>,
    /// Per run: (zs, zu) at each frame, m.
    pub(super) frames: Vec<Vec<(f64, f64)>>,
    /// The road at each frame, m.
    pub(super) frame_road: Vec<f64>,
    /// Per run, when the corner has elements (docs/model.md §8): bump-stop, rebound-stop and
    /// tire force at each frame, N. Empty for the paper's model.
    pub(super) forces: Vec<Vec<[f64; 3]>>,
    pub(super) next_frame: f64,
}

impl Replay {
    pub(in crate::output::rerun) fn new(vehicle: &Vehicle, runs: &[TraceRun]) -> Self {
        // Every run starts at rest in static equilibrium: stops free, the tire at its static load.
        let forces = if vehicle.corner.nonlinear() {
            runs.iter()
                .map(|r| vec![[0.0, 0.0, vehicle.static_tire_load_n(r.load)]])
                .collect()
        } else {
            Vec::new()
        };
        Self {
            road_t: vec![0.0],
            road_z: vec![0.0],
            frame_t: vec![0.0],
            frames: vec![vec![(0.0, 0.0)]; runs.len()],
            frame_road: vec![0.0],
            forces,
            next_frame: FRAME_DT_S,
        }
    }

    /// Keeps the road and the frames of one block.
    pub(in crate::output::rerun) fn push(&mut self, b: &TraceBlock) {
        self.road_t.extend_from_slice(&b.t_s);
        self.road_z.extend_from_slice(&b.road_m);
        for j in 0..b.t_s.len() {
            if b.t_s[j] + 1e-9 >= self.next_frame {
                self.frame_t.push(b.t_s[j]);
                self.frame_road.push(b.road_m[j]);
                for (f, r) in self.frames.iter_mut().zip(&b.runs) {
                    f.push((r.sprung_m[j], r.unsprung_m[j]));
                }
                for (f, r) in self.forces.iter_mut().zip(&b.runs) {
                    let at = |v: &[f64]| v.get(j).copied().unwrap_or(0.0);
                    // A block without the tire force (not the corner kernel): on the ground.
                    f.push([
                        at(&r.bump_stop_force_n),
                        at(&r.rebound_stop_force_n),
                        r.tire_force_n.get(j).copied().unwrap_or(1.0),
                    ]);
                }
                while self.next_frame <= b.t_s[j] + 1e-9 {
                    self.next_frame += FRAME_DT_S;
                }
            }
        }
    }

    /// The camera's height at each frame and at each road sample: the road averaged over
    /// ±1 s (prefix sums over the road samples).
    pub(super) fn camera(&self) -> (Vec<f64>, Vec<f64>) {
        let mut acc = vec![0.0; self.road_z.len() + 1];
        for (k, z) in self.road_z.iter().enumerate() {
            acc[k + 1] = acc[k] + z;
        }
        let level = |t: f64| -> f64 {
            let a = self.road_t.partition_point(|&x| x < t - 1.0);
            let b = self.road_t.partition_point(|&x| x <= t + 1.0);
            if b > a {
                (acc[b] - acc[a]) / (b - a) as f64
            } else {
                0.0
            }
        };
        let frame_level: Vec<f64> = self.frame_t.iter().map(|&t| level(t)).collect();
        let road_level: Vec<f64> = self.road_t.iter().map(|&t| level(t)).collect();
        (frame_level, road_level)
    }

    /// Exaggeration: the largest motion about the camera, or deflection, drawn at most
    /// `MAX_DRAWN`.
    pub(super) fn exaggeration(
        &self,
        cars: &[(usize, usize)],
        frame_level: &[f64],
        road_level: &[f64],
    ) -> f64 {
        let mut peak = self
            .road_z
            .iter()
            .zip(road_level)
            .fold(0.0f64, |a, (z, l)| a.max((z - l).abs()));
        for &(i, _) in cars {
            for (&(zs, zu), l) in self.frames[i].iter().zip(frame_level) {
                peak = peak
                    .max((zs - l).abs())
                    .max((zu - l).abs())
                    .max((zs - zu).abs());
            }
        }
        nice_scale(car::MAX_DRAWN / peak.max(1e-6))
    }

    /// The road in road distance: a flat lead-in behind the start, then the samples no finer
    /// than 2 cm and at most 20 000 points.
    pub(super) fn road_line(&self, v: f64, scale: f64) -> Vec<(f32, f32)> {
        let mut road = vec![(-4.0 * car::VIEW_HALF_WIDTH, 0.0f32), (0.0, 0.0)];
        let step = (self.road_t.len() / 20_000).max(1);
        let mut last_x = 0.0;
        for (k, (&t, &z)) in self.road_t.iter().zip(&self.road_z).enumerate() {
            let x = v * t;
            if (k % step == 0 && x - last_x >= 0.02) || k + 1 == self.road_t.len() {
                road.push((x as f32, (z * scale) as f32));
                last_x = x;
            }
        }
        road
    }
}
