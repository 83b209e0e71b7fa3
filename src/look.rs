//! What the report's page and the Rerun recording draw alike: the heatmaps' colour scale, the
//! rule for drawing many seeds, and the transmissibility's frequency grid. The report and the
//! outputs both import these; neither imports the other for them.

/// Most seeds drawn as one curve each in the sweeps; with more, the figures draw per speed
/// the band between the seeds' min and max and their median.
pub(crate) const SEED_CURVES: usize = 5;

/// Whether a figure of `seeds` seeds draws their band and median instead of one curve each.
pub(crate) fn seed_bands(seeds: usize) -> bool {
    seeds > SEED_CURVES
}

/// The colour scale of every heatmap (viridis, five stops): `t` from 0 (low) to 1 (high).
pub(crate) fn scale_color(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * (STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f64;
    std::array::from_fn(|k| (STOPS[i][k] * (1.0 - f) + STOPS[i + 1][k] * f).round() as u8)
}

/// Points of the transmissibility's frequency grid: log-spaced from
/// [`TRANSMISSIBILITY_MIN_HZ`] to [`TRANSMISSIBILITY_MAX_HZ`].
pub const TRANSMISSIBILITY_POINTS: usize = 200;
pub(crate) const TRANSMISSIBILITY_MIN_HZ: f64 = 0.1;
pub(crate) const TRANSMISSIBILITY_MAX_HZ: f64 = 30.0;

/// The transmissibility's frequency grid, Hz.
pub(crate) fn transmissibility_frequencies_hz() -> Vec<f64> {
    let (lo, hi) = (TRANSMISSIBILITY_MIN_HZ, TRANSMISSIBILITY_MAX_HZ);
    (0..TRANSMISSIBILITY_POINTS)
        .map(|i| lo * (hi / lo).powf(i as f64 / (TRANSMISSIBILITY_POINTS - 1) as f64))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_runs_from_its_first_stop_to_its_last_and_clamps() {
        assert_eq!(scale_color(0.0), [68, 1, 84]);
        assert_eq!(scale_color(1.0), [253, 231, 37]);
        assert_eq!(scale_color(-3.0), scale_color(0.0));
        assert_eq!(scale_color(7.0), scale_color(1.0));
        assert_eq!(scale_color(f64::NAN), scale_color(0.0));
        assert_eq!(scale_color(0.5), [33, 145, 140]);
    }

    #[test]
    fn the_frequency_grid_spans_its_range_log_evenly() {
        let f = transmissibility_frequencies_hz();
        assert_eq!(f.len(), TRANSMISSIBILITY_POINTS);
        assert_eq!(f[0], TRANSMISSIBILITY_MIN_HZ);
        assert!((f[f.len() - 1] - TRANSMISSIBILITY_MAX_HZ).abs() < 1e-12);
        let r: Vec<f64> = f.windows(2).map(|w| w[1] / w[0]).collect();
        assert!(r.iter().all(|q| (q - r[0]).abs() < 1e-12));
        assert!(seed_bands(SEED_CURVES + 1) && !seed_bands(SEED_CURVES));
    }
}
