//! Helpers shared by the integration tests of the gough crates (a dev-dependency only).
//!
//! - [`Rng`]: a small deterministic generator (xorshift64*), so sampled checks are
//!   reproducible without a random-number crate;
//! - [`reference()`]: reads one file of `data/reference/`, the values computed independently of
//!   this code (see `data/reference/README.md`);
//! - [`fuzz_cases`] and [`fuzz_config`]: the case counts of the fuzz suites, scaled by the
//!   environment variable `GOUGH_FUZZ_CASES` (see `docs/fuzzing.md`);
//! - [`geom`]: plain f64 rotations, products and segment distances for independent checks.
//!
//! ```
//! use gough_test_support::Rng;
//!
//! let (mut a, mut b) = (Rng::new(42), Rng::new(42));
//! let x = a.range(-2.0, 3.0);
//! assert!((-2.0..3.0).contains(&x));
//! assert_eq!(x, b.range(-2.0, 3.0));
//! ```

pub mod geom;

use std::path::PathBuf;

/// xorshift64*; deterministic for a given seed.
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// A generator for `seed` (any value, 0 included).
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [0, 1) (the top 53 bits of [`Rng::next_u64`]).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in the open interval (0, 1).
    pub fn open_unit(&mut self) -> f64 {
        loop {
            let u = self.unit();
            if u > 0.0 {
                return u;
            }
        }
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in the closed unit ball of ℝ³ (rejection from the cube).
    pub fn in_ball(&mut self) -> [f64; 3] {
        loop {
            let v = [0, 1, 2].map(|_| self.range(-1.0, 1.0));
            if v.iter().map(|x| x * x).sum::<f64>() <= 1.0 {
                return v;
            }
        }
    }

    /// Uniform on the unit sphere of ℝ³.
    pub fn on_sphere(&mut self) -> [f64; 3] {
        loop {
            let v = self.in_ball();
            let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if n > 1e-3 {
                return v.map(|x| x / n);
            }
        }
    }
}

/// The directory `data/reference/` of the repository.
#[must_use]
pub fn reference_dir() -> PathBuf {
    [env!("CARGO_MANIFEST_DIR"), "..", "..", "data", "reference"]
        .iter()
        .collect()
}

/// Reads `data/reference/<name>` (independent reference data, see its README) as JSON.
///
/// # Panics
/// When the file is missing or is not valid JSON: the reference files are committed, so
/// either means a broken checkout.
#[must_use]
pub fn reference(name: &str) -> serde_json::Value {
    let p = reference_dir().join(name);
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| {
        panic!(
            "missing reference file data/reference/{name} ({e}): it is produced by \
             scripts/reference (see data/reference/README.md) and must be committed"
        )
    });
    serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("data/reference/{name} is not valid JSON: {e}"))
}

/// Cases of the cheap fuzz properties: `GOUGH_FUZZ_CASES` (a positive integer), default 1024.
#[must_use]
pub fn fuzz_cases() -> u32 {
    std::env::var("GOUGH_FUZZ_CASES")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .filter(|&n: &u32| n > 0)
        .unwrap_or(1024)
}

/// proptest configuration of a fuzz property: `fuzz_cases() / divisor` cases (at least one),
/// rejections never fatal, failures recorded in `proptest-regressions/fuzz.txt` of the crate
/// (cargo runs integration tests from the crate's directory).
#[must_use]
pub fn fuzz_config(divisor: u32) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        max_global_rejects: 1 << 20,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct("proptest-regressions/fuzz.txt"),
        )),
        ..proptest::test_runner::Config::with_cases((fuzz_cases() / divisor.max(1)).max(1))
    }
}
