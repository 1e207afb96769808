//! Vestibular models as continuous state-space systems (reference sheet §4).
//!
//! Semicircular canals, angular rate → perceived rate:
//! `ω̂/ω = T_L T_a s² / ((T_L s + 1)(T_S s + 1)(T_a s + 1))`.
//! Otoliths, specific force → perceived specific force:
//! `f̂/f = K (τ_A s + 1) / ((τ_L s + 1)(τ_S s + 1))`.
//! Both realised in controllable-canonical form built from the factored form.

use super::linear::poly_mul;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Otolith model parameters; defaults Young & Meiry (K 0.4, τ_A 13.2 s, τ_L 5.33 s, τ_S 0.66 s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OtolithParams {
    /// Gain K (dimensionless).
    pub gain: f64,
    /// Lead time constant τ_A (s).
    pub tau_a_s: f64,
    /// Long lag time constant τ_L (s).
    pub tau_l_s: f64,
    /// Short lag time constant τ_S (s).
    pub tau_s_s: f64,
}

impl Default for OtolithParams {
    fn default() -> Self {
        OtolithParams {
            gain: 0.4,
            tau_a_s: 13.2,
            tau_l_s: 5.33,
            tau_s_s: 0.66,
        }
    }
}

/// Semicircular-canal model parameters (long, short and adaptation time constants).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CanalParams {
    /// Long time constant T_L (s).
    pub tau_l_s: f64,
    /// Short time constant T_S (s).
    pub tau_s_s: f64,
    /// Adaptation time constant T_a (s).
    pub tau_a_s: f64,
}

impl CanalParams {
    /// Reference sheet §4.1: roll 6.1 / 0.1 / 30 s.
    pub const ROLL: CanalParams = CanalParams {
        tau_l_s: 6.1,
        tau_s_s: 0.1,
        tau_a_s: 30.0,
    };
    /// Pitch 5.3 / 0.1 / 30 s.
    pub const PITCH: CanalParams = CanalParams {
        tau_l_s: 5.3,
        tau_s_s: 0.1,
        tau_a_s: 30.0,
    };
    /// Yaw 10.2 / 0.1 / 30 s.
    pub const YAW: CanalParams = CanalParams {
        tau_l_s: 10.2,
        tau_s_s: 0.1,
        tau_a_s: 30.0,
    };
}

/// A single-input single-output continuous system (A, B, C, D).
#[derive(Debug, Clone, PartialEq)]
pub struct Siso {
    /// State matrix A (n×n).
    pub a: DMatrix<f64>,
    /// Input matrix B (n×1).
    pub b: DMatrix<f64>,
    /// Output matrix C (1×n).
    pub c: DMatrix<f64>,
    /// Feedthrough D.
    pub d: f64,
}

impl Siso {
    /// Strictly proper `num(s)/den(s)`, coefficients highest power first, `den` monic after
    /// normalisation; realised with state `[y, ẏ, …]` of `1/den`.
    pub fn from_transfer_function(num: &[f64], den: &[f64]) -> Siso {
        let lead = den[0];
        let n = den.len() - 1;
        let den: Vec<f64> = den.iter().map(|v| v / lead).collect();
        let num: Vec<f64> = num.iter().map(|v| v / lead).collect();
        assert!(num.len() <= n, "transfer function must be strictly proper");
        let mut a = DMatrix::zeros(n, n);
        for i in 0..n - 1 {
            a[(i, i + 1)] = 1.0;
        }
        for j in 0..n {
            a[(n - 1, j)] = -den[n - j];
        }
        let mut b = DMatrix::zeros(n, 1);
        b[n - 1] = 1.0;
        let mut c = DMatrix::zeros(1, n);
        for (k, coef) in num.iter().rev().enumerate() {
            c[k] = *coef;
        }
        Siso { a, b, c, d: 0.0 }
    }

    /// Number of states n.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Frequency-response magnitude |H(jω)|.
    pub fn magnitude(&self, w_radps: f64) -> f64 {
        use nalgebra::Complex;
        let n = self.order();
        let mut m = DMatrix::<Complex<f64>>::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                m[(i, j)] = Complex::new(-self.a[(i, j)], 0.0);
            }
            m[(i, i)] += Complex::new(0.0, w_radps);
        }
        let b = self.b.map(|v| Complex::new(v, 0.0));
        let x = m.lu().solve(&b).expect("jωI − A is regular off the poles");
        let y: Complex<f64> = (0..n).map(|i| x[i] * self.c[i]).sum::<Complex<f64>>() + self.d;
        y.norm()
    }
}

/// The otolith model as a state-space system.
pub fn otolith(p: &OtolithParams) -> Siso {
    let num = [p.gain * p.tau_a_s, p.gain];
    let den = poly_mul(&[p.tau_l_s, 1.0], &[p.tau_s_s, 1.0]);
    Siso::from_transfer_function(&num, &den)
}

/// The semicircular-canal model as a state-space system.
pub fn canal(p: &CanalParams) -> Siso {
    let num = [p.tau_l_s * p.tau_a_s, 0.0, 0.0];
    let den = poly_mul(
        &poly_mul(&[p.tau_l_s, 1.0], &[p.tau_s_s, 1.0]),
        &[p.tau_a_s, 1.0],
    );
    Siso::from_transfer_function(&num, &den)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference sheet §4.4: SCC (6.1/0.1/30) |H| at 0.01, 0.1, 1, 10 rad/s.
    #[test]
    fn canal_magnitudes() {
        let scc = canal(&CanalParams::ROLL);
        for (w, expected) in [(0.01, 0.0175), (0.1, 0.494), (1.0, 0.981), (10.0, 0.707)] {
            let m = scc.magnitude(w);
            assert!((m - expected).abs() < 1.5e-3, "|H(j{w})| = {m}");
        }
    }

    /// Otolith Young–Meiry |H| at 0, 0.1, 1, 10 rad/s = 0.400, 0.583, 0.815, 0.148.
    #[test]
    fn otolith_magnitudes() {
        let oto = otolith(&OtolithParams::default());
        for (w, expected) in [(0.0, 0.400), (0.1, 0.583), (1.0, 0.815), (10.0, 0.148)] {
            let m = oto.magnitude(w);
            assert!((m - expected).abs() < 1.5e-3, "|H(j{w})| = {m}");
        }
    }

    #[test]
    fn otolith_realisation_matches_reference_coefficients() {
        // Reference sheet §3.3: A = [[−1.70277, −0.28427], [1, 0]], C = [1.50094, 0.11371]
        // with state order [ẏ, y]; ours is [y, ẏ].
        let oto = otolith(&OtolithParams::default());
        assert!((oto.a[(1, 1)] + 1.70277).abs() < 1e-5);
        assert!((oto.a[(1, 0)] + 0.28427).abs() < 1e-5);
        assert!((oto.c[1] - 1.50094).abs() < 1e-5);
        assert!((oto.c[0] - 0.11371).abs() < 1e-5);
    }
}
