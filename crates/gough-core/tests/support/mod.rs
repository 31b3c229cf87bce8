//! Shared by the integration tests of several crates (included with `#[path]`).
#![allow(dead_code)]

/// xorshift64*; deterministic.
pub struct Rng(pub u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// Reads `data/reference/<name>` (independent reference data, see its README).
pub fn reference(name: &str) -> serde_json::Value {
    let p: std::path::PathBuf = [
        env!("CARGO_MANIFEST_DIR"),
        "..",
        "..",
        "data",
        "reference",
        name,
    ]
    .iter()
    .collect();
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| {
        panic!(
            "missing reference file data/reference/{name} ({e}): it is produced by \
             scripts/reference (see data/reference/README.md) and must be committed"
        )
    });
    serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("data/reference/{name} is not valid JSON: {e}"))
}
