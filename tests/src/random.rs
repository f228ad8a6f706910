//! Deterministic random numbers and states for the tests (no dependency).

use gyrodyn_deriver::eval::State;
use gyrodyn_deriver::model::{CoordRole, JointKind, Model};

/// SplitMix64: a tiny deterministic PRNG (no dependency, no API churn).
pub struct Rng(u64);

impl Rng {
    /// A generator whose sequence is fixed by `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A seed that depends on the spec's file name and the test, not on how
/// many other specs there are (FNV-1a).
pub fn seed(file: &str, test: u64) -> u64 {
    file.bytes().fold(0xCBF2_9CE4_8422_2325 ^ test, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3))
}

/// A random state: revolute q in [-pi, pi], prismatic in [-0.3, 0.3] m;
/// qd in [-3, 3] (spin coordinates [-1500, 1500] rad/s); qdd in [-20, 20].
pub fn random_state(model: &Model, rng: &mut Rng) -> State {
    let pi = std::f64::consts::PI;
    let mut s = State { q: Vec::new(), qd: Vec::new(), qdd: Vec::new() };
    for c in &model.coords {
        s.q.push(match c.kind {
            JointKind::Revolute => rng.uniform(-pi, pi),
            JointKind::Prismatic => rng.uniform(-0.3, 0.3),
        });
        s.qd.push(match c.role {
            CoordRole::Spin(_) => rng.uniform(-1500.0, 1500.0),
            _ => rng.uniform(-3.0, 3.0),
        });
        s.qdd.push(rng.uniform(-20.0, 20.0));
    }
    s
}
