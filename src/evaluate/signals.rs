//! Comparisons of two equally sampled signals `a` (aircraft) and `p` (platform).

/// Root-mean-square of `p − a`.
pub fn rms_error(a: &[f64], p: &[f64]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    (a.iter().zip(p).map(|(x, y)| (y - x).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

/// Largest |p − a|.
pub fn peak_error(a: &[f64], p: &[f64]) -> f64 {
    a.iter()
        .zip(p)
        .map(|(x, y)| (y - x).abs())
        .fold(0.0, f64::max)
}

/// Pearson correlation; 0 when either signal is constant, 1 when both are identical.
pub fn correlation(a: &[f64], p: &[f64]) -> f64 {
    let n = a.len().min(p.len());
    if n < 2 {
        return 0.0;
    }
    let (ma, mp) = (
        a[..n].iter().sum::<f64>() / n as f64,
        p[..n].iter().sum::<f64>() / n as f64,
    );
    let (mut sab, mut saa, mut spp) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let (x, y) = (a[k] - ma, p[k] - mp);
        sab += x * y;
        saa += x * x;
        spp += y * y;
    }
    if saa <= 1e-300 && spp <= 1e-300 {
        return if a[..n] == p[..n] { 1.0 } else { 0.0 };
    }
    if saa <= 1e-300 || spp <= 1e-300 {
        return 0.0;
    }
    sab / (saa * spp).sqrt()
}

/// Time (s) with the platform signal above the threshold and of opposite sign to the aircraft
/// signal: `|p| > th ∧ p·a < 0`.
pub fn false_cue_s(a: &[f64], p: &[f64], threshold: f64, dt_s: f64) -> f64 {
    a.iter()
        .zip(p)
        .filter(|(x, y)| y.abs() > threshold && *x * *y < 0.0)
        .count() as f64
        * dt_s
}

/// Time (s) with the aircraft signal above the threshold and the platform's below it.
pub fn missing_cue_s(a: &[f64], p: &[f64], threshold: f64, dt_s: f64) -> f64 {
    a.iter()
        .zip(p)
        .filter(|(x, y)| x.abs() > threshold && y.abs() <= threshold)
        .count() as f64
        * dt_s
}

/// Delay (s, ≥ 0) of `p` behind `a` that maximises their normalised cross-correlation,
/// searched up to `max_lag_s`: `argmax_τ corr(a(t), p(t + τ))` over the overlapping samples.
/// 0 when the signals do not correlate at any lag.
pub fn lag_s(a: &[f64], p: &[f64], dt_s: f64, max_lag_s: f64) -> f64 {
    let n = a.len().min(p.len());
    let max_lag = ((max_lag_s / dt_s).round() as usize).min(n / 2);
    let mut best = (0usize, 0.0f64);
    for lag in 0..=max_lag {
        let c = correlation(&a[..n - lag], &p[lag..n]);
        if c > best.1 + 1e-12 {
            best = (lag, c);
        }
    }
    best.0 as f64 * dt_s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wave(n: usize, dt: f64, delay: f64) -> Vec<f64> {
        (0..n)
            .map(|k| {
                (0.7 * (k as f64 * dt - delay)).sin() + 0.4 * (1.9 * (k as f64 * dt - delay)).sin()
            })
            .collect()
    }

    #[test]
    fn identical_signals_have_zero_error_and_full_correlation() {
        let a = wave(1000, 0.01, 0.0);
        assert_eq!(rms_error(&a, &a), 0.0);
        assert_eq!(peak_error(&a, &a), 0.0);
        assert!((correlation(&a, &a) - 1.0).abs() < 1e-12);
        assert_eq!(lag_s(&a, &a, 0.01, 2.0), 0.0);
        assert_eq!(false_cue_s(&a, &a, 0.1, 0.01), 0.0);
        assert_eq!(missing_cue_s(&a, &a, 0.1, 0.01), 0.0);
    }

    #[test]
    fn a_pure_delay_gives_that_lag() {
        let a = wave(3000, 0.01, 0.0);
        let p = wave(3000, 0.01, 0.35);
        assert!((lag_s(&a, &p, 0.01, 2.0) - 0.35).abs() < 0.011);
    }

    #[test]
    fn a_sign_flip_gives_false_cue_time_equal_to_its_duration() {
        let dt = 0.01;
        let a: Vec<f64> = (0..1000).map(|_| 0.5).collect();
        // Platform follows, except for 2.5 s (250 samples) where it reverses.
        let p: Vec<f64> = (0..1000)
            .map(|k| if (300..550).contains(&k) { -0.5 } else { 0.5 })
            .collect();
        assert!((false_cue_s(&a, &p, 0.1, dt) - 2.5).abs() < 1e-9);
        assert!(correlation(&a, &p).abs() <= 1.0);
        // Missing cue: platform silent for 1 s.
        let q: Vec<f64> = (0..1000).map(|k| if k < 100 { 0.0 } else { 0.5 }).collect();
        assert!((missing_cue_s(&a, &q, 0.1, dt) - 1.0).abs() < 1e-9);
    }
}
