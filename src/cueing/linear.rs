//! Continuous-time linear systems `ẋ = Ax + Bu`, `y = Cx + Du`, discretised for a fixed step
//! by the trapezoidal rule, which is exactly the bilinear (Tustin) transform
//! `s = (2/h)(1 − z⁻¹)/(1 + z⁻¹)`:
//! `x[k+1] = A_d x[k] + B_d (u[k] + u[k+1])`, `A_d = (I − Ah/2)⁻¹(I + Ah/2)`,
//! `B_d = (I − Ah/2)⁻¹ B h/2`, `y[k+1] = C x[k+1] + D u[k+1]`.
//! Filters are therefore specified by their transfer function and behave the same at any
//! loop rate (up to the transform's frequency warping, small below a tenth of the rate).

use nalgebra::{SMatrix, SVector};

/// A continuous system's matrices with N states, M inputs, P outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Continuous<const N: usize, const M: usize, const P: usize> {
    /// State matrix A (N×N).
    pub a: SMatrix<f64, N, N>,
    /// Input matrix B (N×M).
    pub b: SMatrix<f64, N, M>,
    /// Output matrix C (P×N).
    pub c: SMatrix<f64, P, N>,
    /// Feedthrough matrix D (P×M).
    pub d: SMatrix<f64, P, M>,
}

impl<const N: usize, const M: usize, const P: usize> Continuous<N, M, P> {
    /// The state that is at rest for a constant input `u`: `x = −A⁻¹ B u`. `None` when `A` is
    /// singular (the system holds an integrator and has no unique rest state).
    pub fn steady_state(&self, u: &SVector<f64, M>) -> Option<SVector<f64, N>> {
        let inverse = self.a.try_inverse()?;
        Some(-(inverse * self.b * u))
    }
}

/// The discretised system with its state and the previous input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discrete<const N: usize, const M: usize, const P: usize> {
    /// The continuous system it was discretised from.
    pub continuous: Continuous<N, M, P>,
    a_d: SMatrix<f64, N, N>,
    b_d: SMatrix<f64, N, M>,
    x: SVector<f64, N>,
    u_prev: SVector<f64, M>,
}

impl<const N: usize, const M: usize, const P: usize> Discrete<N, M, P> {
    /// Discretise for step `dt_s`. Fails only if `I − A·dt/2` is singular, which for a stable
    /// or marginally stable `A` cannot happen.
    pub fn new(continuous: Continuous<N, M, P>, dt_s: f64) -> Option<Self> {
        let half = dt_s * 0.5;
        let eye = SMatrix::<f64, N, N>::identity();
        let m_inv = (eye - continuous.a * half).try_inverse()?;
        Some(Discrete {
            continuous,
            a_d: m_inv * (eye + continuous.a * half),
            b_d: m_inv * continuous.b * half,
            x: SVector::zeros(),
            u_prev: SVector::zeros(),
        })
    }

    /// Put the system at rest for a constant input; returns the outputs there.
    /// Systems with an integrator are set to zero state with that input.
    pub fn reset_steady(&mut self, u: &SVector<f64, M>) -> SVector<f64, P> {
        self.x = self
            .continuous
            .steady_state(u)
            .unwrap_or_else(SVector::zeros);
        self.u_prev = *u;
        self.output(u)
    }

    /// Advance one step with the new input; returns the outputs at the new time.
    #[inline]
    pub fn step(&mut self, u: &SVector<f64, M>) -> SVector<f64, P> {
        self.x = self.a_d * self.x + self.b_d * (self.u_prev + u);
        self.u_prev = *u;
        self.output(u)
    }

    #[inline]
    fn output(&self, u: &SVector<f64, M>) -> SVector<f64, P> {
        self.continuous.c * self.x + self.continuous.d * u
    }

    /// The current state `x[k]`.
    pub fn state(&self) -> &SVector<f64, N> {
        &self.x
    }
}

/// Controllable-canonical realisation of `1/D(s)` with `D(s) = sᴺ + d_{N−1}sᴺ⁻¹ + … + d₀`
/// (`den_low_first = [d₀, …, d_{N−1}]`): state `x = [y, ẏ, …, y⁽ᴺ⁻¹⁾]`, `y = u/D(s)`.
/// Any numerator of degree ≤ N is then a row of C (and D for degree N): see
/// [`derivative_row`].
pub fn companion<const N: usize>(
    den_low_first: [f64; N],
) -> (SMatrix<f64, N, N>, SMatrix<f64, N, 1>) {
    let mut a = SMatrix::<f64, N, N>::zeros();
    for i in 0..N - 1 {
        a[(i, i + 1)] = 1.0;
    }
    for (j, d) in den_low_first.iter().enumerate() {
        a[(N - 1, j)] = -d;
    }
    let mut b = SMatrix::<f64, N, 1>::zeros();
    b[N - 1] = 1.0;
    (a, b)
}

/// Output row `(C, D)` giving `sᵏ/D(s)` in the realisation of [`companion`], for k ≤ N.
pub fn derivative_row<const N: usize>(
    den_low_first: [f64; N],
    k: usize,
) -> (SMatrix<f64, 1, N>, f64) {
    let mut c = SMatrix::<f64, 1, N>::zeros();
    if k < N {
        c[k] = 1.0;
        (c, 0.0)
    } else {
        // sᴺ/D(s) = 1 − (d_{N−1}sᴺ⁻¹ + … + d₀)/D(s).
        for (j, d) in den_low_first.iter().enumerate() {
            c[j] = -d;
        }
        (c, 1.0)
    }
}

/// Polynomial product, coefficients highest power first.
pub fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SMatrix, Vector1};

    /// Reference sheet §7.4: Tustin of s²/(s² + 2ζωs + ω²), ω = 2.5, ζ = 1, 100 Hz →
    /// b = [0.975461, −1.950922, 0.975461], a = [1, −1.950617, 0.951227]. The trapezoidal
    /// state-space form must give the same step response as that difference equation.
    #[test]
    fn trapezoidal_equals_reference_tustin_coefficients() {
        let (w, z) = (2.5, 1.0);
        let den = [w * w, 2.0 * z * w];
        let (a, b) = companion(den);
        let (c, d) = derivative_row(den, 2);
        let mut sys = Discrete::new(
            Continuous {
                a,
                b,
                c,
                d: SMatrix::<f64, 1, 1>::new(d),
            },
            0.01,
        )
        .unwrap();
        sys.reset_steady(&Vector1::new(0.0));
        // The sheet's formula at full precision, checked against its printed digits.
        let c = 2.0 * 100.0;
        let a0 = c * c + 2.0 * z * w * c + w * w;
        let bz = [c * c / a0, -2.0 * c * c / a0, c * c / a0];
        let az = [
            1.0,
            2.0 * (w * w - c * c) / a0,
            (c * c - 2.0 * z * w * c + w * w) / a0,
        ];
        for (x, r) in bz.iter().zip([0.975461, -1.950922, 0.975461]) {
            assert!((x - r).abs() < 1e-6);
        }
        for (x, r) in az.iter().zip([1.0, -1.950617, 0.951227]) {
            assert!((x - r).abs() < 1e-6);
        }
        let (mut u1, mut u2, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..300 {
            let y = sys.step(&Vector1::new(1.0))[0];
            let u0 = 1.0;
            let y_ref = bz[0] * u0 + bz[1] * u1 + bz[2] * u2 - az[1] * y1 - az[2] * y2;
            assert!((y - y_ref).abs() < 1e-11, "step {k}: {y} vs {y_ref}");
            (u2, u1, y2, y1) = (u1, u0, y1, y_ref);
        }
    }

    #[test]
    fn first_order_and_low_pass_vectors() {
        // s/(s+1) at 100 Hz → b = [0.995025, −0.995025], a = [1, −0.990050].
        let (a, b) = companion([1.0]);
        let (c, d) = derivative_row([1.0], 1);
        let mut hp = Discrete::new(
            Continuous {
                a,
                b,
                c,
                d: SMatrix::<f64, 1, 1>::new(d),
            },
            0.01,
        )
        .unwrap();
        hp.reset_steady(&Vector1::new(0.0));
        let y0 = hp.step(&Vector1::new(1.0))[0];
        assert!((y0 - 0.995025).abs() < 1e-6);
        let y1 = hp.step(&Vector1::new(1.0))[0];
        assert!((y1 - (0.995025 - 0.995025 + 0.990050 * y0)).abs() < 1e-6);
        // 25/(s²+10s+25) → b = [0.000595, 0.001190, 0.000595].
        let (a, b) = companion([25.0, 10.0]);
        let (c, _) = derivative_row([25.0, 10.0], 0);
        let mut lp = Discrete::new(
            Continuous {
                a,
                b,
                c: c * 25.0,
                d: SMatrix::<f64, 1, 1>::zeros(),
            },
            0.01,
        )
        .unwrap();
        lp.reset_steady(&Vector1::new(0.0));
        assert!((lp.step(&Vector1::new(1.0))[0] - 0.000595).abs() < 1e-6);
    }

    #[test]
    fn steady_state_start_has_no_transient() {
        let (a, b) = companion([25.0, 10.0]);
        let (c, _) = derivative_row([25.0, 10.0], 0);
        let mut lp = Discrete::new(
            Continuous {
                a,
                b,
                c: c * 25.0,
                d: SMatrix::<f64, 1, 1>::zeros(),
            },
            0.001,
        )
        .unwrap();
        let y0 = lp.reset_steady(&Vector1::new(3.0))[0];
        assert!((y0 - 3.0).abs() < 1e-12);
        for _ in 0..1000 {
            assert!((lp.step(&Vector1::new(3.0))[0] - 3.0).abs() < 1e-12);
        }
    }
}
