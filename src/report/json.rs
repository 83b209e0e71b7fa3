//! `report --format json`: the view's serde form. Most of it is derived on the view's types;
//! here are the parts written by hand so the keys stay those of earlier versions: a pair of
//! per-load values as `{"empty": …, "full": …}`, the per-seed ranges as an object keyed by
//! the seed (in numeric order), and a chosen cell's flat `…_empty…`/`…_full…` keys.

use serde::ser::{Serialize, SerializeMap, Serializer};

use super::view::{ChosenCell, Report};
use crate::vehicle::{Load, PerLoad};

/// The report as pretty-printed JSON, with a final newline.
pub fn render(report: &Report) -> serde_json::Result<String> {
    Ok(serde_json::to_string_pretty(report)? + "\n")
}

impl<T: Serialize> Serialize for PerLoad<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(2))?;
        for (load, v) in self.iter() {
            m.serialize_entry(load.as_str(), v)?;
        }
        m.end()
    }
}

/// Per-seed values as an object keyed by the seed, in the order given (numeric in the view).
pub(super) fn per_seed<T: Serialize, S: Serializer>(
    v: &[(u64, T)],
    s: S,
) -> Result<S::Ok, S::Error> {
    let mut m = s.serialize_map(Some(v.len()))?;
    for (seed, x) in v {
        m.serialize_entry(&seed.to_string(), x)?;
    }
    m.end()
}

/// What a pair's key holds when its value is absent.
#[derive(Clone, Copy)]
enum Absent {
    Null,
    Omitted,
}

/// `{name}_empty{unit}` and `{name}_full{unit}`.
fn pair<M: SerializeMap, T: Serialize>(
    m: &mut M,
    (name, unit): (&str, &str),
    v: &PerLoad<Option<T>>,
    absent: PerLoad<Absent>,
) -> Result<(), M::Error> {
    for load in Load::BOTH {
        if v[load].is_some() || matches!(absent[load], Absent::Null) {
            m.serialize_entry(&format!("{name}_{}{unit}", load.as_str()), &v[load])?;
        }
    }
    Ok(())
}

impl Serialize for ChosenCell {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use Absent::{Null, Omitted};
        let both = |a| PerLoad::new(a, a);
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("speed_kmh", &self.speed_kmh)?;
        m.serialize_entry("seed", &self.seed)?;
        for (i, v) in self.indexes.iter().enumerate() {
            m.serialize_entry(&format!("index{}", i + 1), v)?;
        }
        m.serialize_entry("feasible", &self.feasible)?;
        pair(
            &mut m,
            ("weighted_rms", "_m_s2"),
            &self.weighted_rms_m_s2,
            both(Null),
        )?;
        pair(&mut m, ("comfort", ""), &self.comfort, both(Null))?;
        m.serialize_entry(
            "peak_tire_load_coefficient_empty",
            &self.peak_tire_load_coefficient_empty,
        )?;
        // The empty load's time off the ground is in every report; the full load's only
        // where the corner can lift off.
        let time_off_ground = PerLoad::new(Null, Omitted);
        pair(
            &mut m,
            ("time_off_ground", "_s"),
            &self.time_off_ground_s,
            time_off_ground,
        )?;
        for (key, v) in [
            (("bump_stop_contact", "_s"), &self.bump_stop_contact_s),
            (("peak_bump_stop_force", "_n"), &self.peak_bump_stop_force_n),
            (("rebound_stop_contact", "_s"), &self.rebound_stop_contact_s),
            (
                ("peak_rebound_stop_force", "_n"),
                &self.peak_rebound_stop_force_n,
            ),
            (("peak_tire_force", "_n"), &self.peak_tire_force_n),
            (
                ("suspension_damage", "_per_km"),
                &self.suspension_damage_per_km,
            ),
            (("tire_damage", "_per_km"), &self.tire_damage_per_km),
            (
                ("suspension_damage_ratio", ""),
                &self.suspension_damage_ratio,
            ),
            (("tire_damage_ratio", ""), &self.tire_damage_ratio),
            (
                ("suspension_damage_duty", "_per_km"),
                &self.suspension_damage_duty_per_km,
            ),
            (
                ("tire_damage_duty", "_per_km"),
                &self.tire_damage_duty_per_km,
            ),
        ] {
            pair(&mut m, key, v, both(Omitted))?;
        }
        m.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pair_writes_flat_keys_and_leaves_out_what_may_be_omitted() {
        let cell = |v: PerLoad<Option<f64>>, absent: PerLoad<Absent>| {
            let mut out = Vec::new();
            let mut ser = serde_json::Serializer::new(&mut out);
            let mut m = ser.serialize_map(None).unwrap();
            pair(&mut m, ("peak", "_n"), &v, absent).unwrap();
            SerializeMap::end(m).unwrap();
            String::from_utf8(out).unwrap()
        };
        let both = PerLoad::new(Absent::Omitted, Absent::Omitted);
        assert_eq!(
            cell(PerLoad::new(Some(1.5), Some(2.0)), both),
            r#"{"peak_empty_n":1.5,"peak_full_n":2.0}"#
        );
        assert_eq!(
            cell(PerLoad::new(None, Some(2.0)), both),
            r#"{"peak_full_n":2.0}"#
        );
        assert_eq!(
            cell(
                PerLoad::new(None, None),
                PerLoad::new(Absent::Null, Absent::Omitted)
            ),
            r#"{"peak_empty_n":null}"#
        );
    }

    #[test]
    fn seeds_keep_their_numeric_order_as_keys() {
        let mut out = Vec::new();
        per_seed(
            &[(1, 0.5), (2, 0.25), (10, 1.0)],
            &mut serde_json::Serializer::new(&mut out),
        )
        .unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            r#"{"1":0.5,"2":0.25,"10":1.0}"#
        );
    }
}
