//! Fixtures shared by the integration tests: the binary, the test corner and a scenario
//! writer. A test file includes this module with `mod common;` and uses the parts it needs.

// Each test file is its own crate and uses only some of these.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// A small deterministic generator (splitmix64), so that a test's random inputs do not come
/// from suspviz's own generator.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The `suspviz` binary of this build.
pub fn suspviz() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("suspviz").expect("binary built")
}

/// [`VEHICLE`] as a literal, so that `const` scenario texts can be put together with
/// `concat!(…, common::vehicle_toml!(), …)`.
macro_rules! vehicle_toml {
    () => {
        "[vehicle]
sprung_mass_empty_kg = 1500.0
sprung_mass_full_kg = 4200.0
unsprung_mass_kg = 450.0
tire_stiffness_n_per_mm = 1800.0
tire_damping_ns_per_mm = 2.0
"
    };
}
#[allow(unused_imports)] // unused by the test files that write no scenario text
pub(crate) use vehicle_toml;

/// The `[vehicle]` table of the test scenarios: the paper's sprung masses with the unsprung
/// mass and tire data the shipped scenarios assume (docs/model.md §6). Five keys, one a line,
/// after the header line; it ends with a newline.
pub const VEHICLE: &str = vehicle_toml!();

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The paper's truck corner (docs/model.md §6, with the assumed tire) with `corner`'s elements.
pub fn truck(corner: suspviz::physics::Corner) -> suspviz::physics::Vehicle {
    suspviz::physics::Vehicle {
        sprung_mass_empty_kg: 1500.0,
        sprung_mass_full_kg: 4200.0,
        unsprung_mass_kg: 450.0,
        tire_stiffness_n_per_m: 1.8e6,
        tire_damping_ns_per_m: 2.0e3,
        corner,
    }
}
