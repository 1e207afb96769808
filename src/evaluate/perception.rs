//! What the vestibular system perceives from a sampled signal: the otolith and canal models
//! of [`crate::cueing::vestibular`] run by the trapezoidal (Tustin) rule, starting at rest
//! for the first sample.

use crate::cueing::vestibular::{CanalParams, OtolithParams, Siso, canal, otolith};
use nalgebra::{DMatrix, DVector};

/// Pass `u` (sampled at `dt_s`) through the model.
pub fn filter(model: &Siso, u: &[f64], dt_s: f64) -> Vec<f64> {
    let n = model.order();
    if u.is_empty() {
        return Vec::new();
    }
    let eye = DMatrix::<f64>::identity(n, n);
    let m_inv = (&eye - &model.a * (dt_s / 2.0))
        .try_inverse()
        .unwrap_or_else(|| eye.clone());
    let a_d = &m_inv * (&eye + &model.a * (dt_s / 2.0));
    let b_d: DVector<f64> = (&m_inv * &model.b * (dt_s / 2.0)).column(0).into_owned();
    let c: DVector<f64> = model.c.row(0).transpose();
    // Rest state for the first input: x = −A⁻¹ B u₀.
    let mut x: DVector<f64> = model
        .a
        .clone()
        .try_inverse()
        .map(|inv| -(inv * &model.b * u[0]).column(0).into_owned())
        .unwrap_or_else(|| DVector::zeros(n));
    let mut prev = u[0];
    let mut out = Vec::with_capacity(u.len());
    for &v in u {
        x = &a_d * &x + &b_d * (prev + v);
        prev = v;
        out.push(c.dot(&x) + model.d * v);
    }
    out
}

/// Perceived specific force (otolith) of one axis.
pub fn perceived_force(u: &[f64], dt_s: f64, params: &OtolithParams) -> Vec<f64> {
    filter(&otolith(params), u, dt_s)
}

/// Perceived angular rate (semicircular canal) of one axis.
pub fn perceived_rate(u: &[f64], dt_s: f64, params: &CanalParams) -> Vec<f64> {
    filter(&canal(params), u, dt_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference sheet §4.4: canal (6.1/0.1/30) unit step: peak 0.924 at 0.40 s, 0.064 at
    /// 10 s, −0.085 at 30 s.
    #[test]
    fn canal_step_response_matches_reference() {
        let dt = 0.001;
        let u: Vec<f64> = (0..40_000)
            .map(|k| if k == 0 { 0.0 } else { 1.0 })
            .collect();
        let y = perceived_rate(&u, dt, &CanalParams::ROLL);
        let (k_peak, peak) =
            y.iter().enumerate().fold(
                (0, f64::MIN),
                |b, (k, v)| if *v > b.1 { (k, *v) } else { b },
            );
        assert!((peak - 0.924).abs() < 0.005, "{peak}");
        assert!((k_peak as f64 * dt - 0.40).abs() < 0.02);
        assert!((y[10_000] - 0.064).abs() < 0.003, "{}", y[10_000]);
        assert!((y[30_000] + 0.085).abs() < 0.003, "{}", y[30_000]);
    }

    #[test]
    fn starts_at_rest_for_the_first_sample() {
        let u = vec![2.0; 500];
        let y = perceived_force(&u, 0.01, &OtolithParams::default());
        assert!(y.iter().all(|v| (v - 0.8).abs() < 1e-9), "DC gain 0.4 × 2");
    }
}
