//! Traced runs: the time series of a batch's runs, handed over block by block.

use super::kernel::{
    CornerSignals, SIG_ACC, SIG_BUMP, SIG_REBOUND, SIG_SUSPENSION_FORCE, SIG_TIRE, SIG_TIRE_FORCE,
    SIG_W, SIG_ZU, Signals,
};
use super::{BLOCK, LANES, RunStats, Sim};

/// Samples of traced runs, one block at a time (already decimated).
#[derive(Debug, Default, Clone)]
pub struct TraceBlock {
    /// Time at each sample, s.
    pub t_s: Vec<f64>,
    /// Road displacement, m.
    pub road_m: Vec<f64>,
    /// Per traced run, in the order given.
    pub runs: Vec<RunTrace>,
}

/// Signals of one traced run over one block.
#[derive(Debug, Default, Clone)]
pub struct RunTrace {
    /// Sprung displacement from static equilibrium, m.
    pub sprung_m: Vec<f64>,
    /// Unsprung displacement from static equilibrium, m.
    pub unsprung_m: Vec<f64>,
    /// Sprung acceleration, m/s².
    pub sprung_acceleration_m_s2: Vec<f64>,
    /// Suspension deformation `zs − zu − Δ` (negative in compression), m.
    pub deformation_m: Vec<f64>,
    /// Tire dynamic load coefficient `(zu − zr)/Δt` (with lift-off `(W − F_tire)/W`), –.
    pub tire_load_coefficient: Vec<f64>,
    /// Corner kernel only (empty otherwise): bump-stop force (pushing the masses apart),
    /// rebound-stop force (pulling them together) and total tire force, N.
    pub bump_stop_force_n: Vec<f64>,
    pub rebound_stop_force_n: Vec<f64>,
    pub tire_force_n: Vec<f64>,
    /// Corner kernel only (empty otherwise): the suspension force into the body's mount
    /// (spring, damper and stops; positive in extension), N.
    pub suspension_force_n: Vec<f64>,
    /// With `[damage]`, in the run's last block only: the range histogram of each counted
    /// force over the whole run after the warm-up, every step (not the decimated samples).
    pub spectra: Vec<super::ForceSpectrum>,
}

impl RunTrace {
    /// Appends lane `i`'s sample of one step's signals (and, for a corner with elements, of
    /// its force signals); returns the sprung displacement it pushed.
    pub(super) fn push_step(
        &mut self,
        sig: &Signals,
        forces: Option<&CornerSignals>,
        i: usize,
        static_defl: f64,
    ) -> f64 {
        let at = |signal: usize| sig[signal * LANES + i];
        let (w, zu) = (at(SIG_W), at(SIG_ZU));
        self.sprung_m.push(w + zu);
        self.unsprung_m.push(zu);
        self.sprung_acceleration_m_s2.push(at(SIG_ACC));
        self.deformation_m.push(w - static_defl);
        self.tire_load_coefficient.push(at(SIG_TIRE));
        if let Some(f) = forces {
            let at2 = |signal: usize| f[signal * LANES + i];
            self.bump_stop_force_n.push(at2(SIG_BUMP));
            self.rebound_stop_force_n.push(at2(SIG_REBOUND));
            self.tire_force_n.push(at2(SIG_TIRE_FORCE));
            self.suspension_force_n.push(at2(SIG_SUSPENSION_FORCE));
        }
        w + zu
    }

    /// Every signal, in one order (the order of [`RunTrace::signals_of`]).
    fn signals(&mut self) -> [&mut Vec<f64>; 9] {
        [
            &mut self.sprung_m,
            &mut self.unsprung_m,
            &mut self.sprung_acceleration_m_s2,
            &mut self.deformation_m,
            &mut self.tire_load_coefficient,
            &mut self.bump_stop_force_n,
            &mut self.rebound_stop_force_n,
            &mut self.tire_force_n,
            &mut self.suspension_force_n,
        ]
    }

    /// Every signal of `r`, read only, in the order of [`RunTrace::signals`].
    fn signals_of(r: &RunTrace) -> [&Vec<f64>; 9] {
        [
            &r.sprung_m,
            &r.unsprung_m,
            &r.sprung_acceleration_m_s2,
            &r.deformation_m,
            &r.tire_load_coefficient,
            &r.bump_stop_force_n,
            &r.rebound_stop_force_n,
            &r.tire_force_n,
            &r.suspension_force_n,
        ]
    }

    /// Appends `other`'s samples (the next block of the same run).
    pub(super) fn append(&mut self, other: &RunTrace) {
        for (v, o) in self.signals().into_iter().zip(Self::signals_of(other)) {
            v.extend_from_slice(o);
        }
        self.spectra.extend(other.spectra.iter().cloned());
    }

    /// Empties every signal, keeping the buffers.
    pub(super) fn clear(&mut self) {
        self.signals().into_iter().for_each(Vec::clear);
        self.spectra.clear();
    }
}

/// Steps the batch of `sim` (at most [`LANES`] runs) and hands the time series of its runs
/// at positions `lanes` to `sink`, block by block, every `decimate`-th sample.
pub(super) fn traced(
    sim: &Sim,
    decimate: usize,
    lanes: &[usize],
    mut sink: impl FnMut(&TraceBlock) -> anyhow::Result<()>,
) -> anyhow::Result<Vec<RunStats>> {
    assert!(
        lanes.iter().all(|&l| l < sim.runs.len()),
        "traced lanes are runs of the batch"
    );
    let decimate = decimate.max(1);
    let mut batch = sim.batch(sim.runs, None);
    let steps = batch.steps;
    let (static_defl, dt) = (batch.static_defl, batch.dt);
    if let Some(d) = batch.damage.as_mut() {
        d.keep_spectra(lanes);
    }
    // Steps handed to the sink at a time.
    let chunk = 64 * BLOCK as u64;
    let mut out = TraceBlock {
        runs: vec![RunTrace::default(); lanes.len()],
        ..Default::default()
    };
    while batch.k < steps {
        out.t_s.clear();
        out.road_m.clear();
        out.runs.iter_mut().for_each(RunTrace::clear);
        let end = (batch.k + chunk).min(steps);
        let corner = batch.p.corner.is_some();
        while let Some((start, road, signals, signals2)) = batch.next_block(end) {
            for (j, ((step_sig, step_sig2), r)) in
                signals.iter().zip(signals2).zip(road).enumerate()
            {
                let step = start + j as u64 + 1;
                if !step.is_multiple_of(decimate as u64) {
                    continue;
                }
                out.t_s.push(step as f64 * dt);
                out.road_m.push(r.z_end);
                for (&i, run) in lanes.iter().zip(out.runs.iter_mut()) {
                    run.push_step(step_sig, corner.then_some(step_sig2), i, static_defl[i]);
                }
            }
        }
        if batch.k >= steps
            && let Some(d) = batch.damage.as_ref()
        {
            let km = d.km(steps - batch.warm, dt);
            for (&i, run) in lanes.iter().zip(out.runs.iter_mut()) {
                run.spectra = d.spectra_of(i, km);
            }
        }
        // The last block carries the spectra even when decimation leaves it no sample.
        if !out.t_s.is_empty() || out.runs.iter().any(|r| !r.spectra.is_empty()) {
            sink(&out)?;
        }
    }
    Ok(batch.finish())
}
