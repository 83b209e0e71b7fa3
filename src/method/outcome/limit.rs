//! The design requirements a cell is judged by (docs/model.md §5.2, §8).

use crate::scenario::Scenario;

/// A design requirement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Limit {
    /// Index4 < 0: the suspension must not top out when empty.
    Index4TopOut,
    /// Index5 > −travel: the suspension must not reach the bump stop when full.
    Index5BumpStop,
    /// Index3 below the cap.
    Index3TireLoad,
    /// The peak bump-stop force, either load, below `limits.bump_stop_force_n`.
    BumpStopForce,
    /// The time off the ground, either load, below `limits.time_off_ground_s`.
    TimeOffGround,
    /// The pseudo-damage per km, either load and each force counted, below
    /// `limits.relative_damage` times the initial selection's (docs/model.md §11.3).
    RelativeDamage,
}

impl Limit {
    /// Every limit, in margin order.
    pub const ALL: [Limit; 6] = [
        Limit::Index4TopOut,
        Limit::Index5BumpStop,
        Limit::Index3TireLoad,
        Limit::BumpStopForce,
        Limit::TimeOffGround,
        Limit::RelativeDamage,
    ];

    pub fn describe(self) -> &'static str {
        match self {
            Limit::Index4TopOut => "Index4 < 0 (tops out, empty)",
            Limit::Index5BumpStop => "Index5 > −travel (bump stop, full)",
            Limit::Index3TireLoad => "Index3 < tire load cap",
            Limit::BumpStopForce => "peak bump-stop force < cap (either load)",
            Limit::TimeOffGround => "time off the ground < cap (either load)",
            Limit::RelativeDamage => {
                "pseudo-damage per km < cap × the initial selection's (either load, each force)"
            }
        }
    }

    /// A short name for legends: `Index5 (bump stop)`.
    pub fn short_name(self) -> &'static str {
        match self {
            Limit::Index4TopOut => "Index4 (tops out)",
            Limit::Index5BumpStop => "Index5 (bump stop)",
            Limit::Index3TireLoad => "Index3 (tire load cap)",
            Limit::BumpStopForce => "bump-stop force cap",
            Limit::TimeOffGround => "time off the ground cap",
            Limit::RelativeDamage => "relative damage cap",
        }
    }

    /// The index a limit bounds (0 for Index1 … 6 for Index7) and its bound in the units of
    /// the tables (Index4: 0 mm; Index5: −travel mm; Index3: the cap), for drawing; `None`
    /// for the limits that bound no index (the bump-stop force, the time off the ground).
    pub fn bound(self, scenario: &Scenario) -> Option<(usize, f64)> {
        match self {
            Limit::Index4TopOut => Some((3, 0.0)),
            Limit::Index5BumpStop => Some((4, -scenario.travel_limit_m * 1e3)),
            Limit::Index3TireLoad => Some((2, scenario.tire_load_cap.unwrap_or(f64::INFINITY))),
            Limit::BumpStopForce | Limit::TimeOffGround | Limit::RelativeDamage => None,
        }
    }

    /// The cap of a limit that bounds no index, in its unit (N, s; the relative damage's
    /// is a ratio).
    pub fn cap(self, scenario: &Scenario) -> Option<f64> {
        match self {
            Limit::BumpStopForce => scenario.bump_stop_force_cap,
            Limit::TimeOffGround => scenario.time_off_ground_cap,
            Limit::RelativeDamage => scenario.relative_damage_cap,
            _ => None,
        }
    }

    /// The limit that bounds index `i` (0-based) in a scenario, if any.
    pub fn on_index(scenario: &Scenario, i: usize) -> Option<Limit> {
        Limit::of(scenario)
            .into_iter()
            .find(|l| l.bound(scenario).is_some_and(|b| b.0 == i))
    }

    /// The limits a scenario checks, in margin order.
    pub fn of(scenario: &Scenario) -> Vec<Limit> {
        Limit::ALL
            .into_iter()
            .filter(|l| match l {
                Limit::Index4TopOut | Limit::Index5BumpStop => true,
                Limit::Index3TireLoad => scenario.tire_load_cap.is_some(),
                Limit::BumpStopForce => scenario.bump_stop_force_cap.is_some(),
                Limit::TimeOffGround => scenario.time_off_ground_cap.is_some(),
                Limit::RelativeDamage => scenario.relative_damage_cap.is_some(),
            })
            .collect()
    }
}
