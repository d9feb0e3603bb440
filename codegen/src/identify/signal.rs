//! Logs as robots write them: encoder angles and motor torques at a fixed rate,
//! without velocities or accelerations. The angles and the torques go through
//! the same zero-phase low-pass (a Butterworth filter run forwards and backwards,
//! so that it delays nothing and both sides of `tau = Y β` are filtered alike),
//! and the filtered angles are differentiated by central differences; the ends,
//! where the filter has not settled, are cut off.

use std::f64::consts::PI;

/// The Butterworth filter's order (two second-order sections): run forwards and
/// backwards, its magnitude is squared, an order-8 roll-off with no phase.
pub const ORDER: usize = 4;

/// The angles are low-passed at this multiple of the cut-off before they are
/// differentiated; the regressor and the forces at the cut-off itself.
pub const DIFFERENTIATE: f64 = 2.0;

/// A low-pass filter as second-order sections.
#[derive(Clone, Debug)]
pub struct LowPass {
    /// Each section's `(b0, b1, b2, a1, a2)`, `a0 = 1`.
    sections: Vec<[f64; 5]>,
    /// The cut-off, Hz.
    pub cutoff: f64,
    /// The sampling rate, Hz.
    pub rate: f64,
}

impl LowPass {
    /// The order-[`ORDER`] Butterworth low-pass at `cutoff` for samples at `rate`
    /// (bilinear transform, the cut-off pre-warped): `None` unless
    /// `0 < cutoff < rate / 2`.
    pub fn butterworth(cutoff: f64, rate: f64) -> Option<LowPass> {
        if !(cutoff > 0.0 && cutoff < rate / 2.0 && rate.is_finite()) {
            return None;
        }
        let k = (PI * cutoff / rate).tan();
        let sections = (0..ORDER / 2)
            .map(|i| {
                // The analog section s² + 2 sin θ s + 1, θ = π (2i + 1) / (2N).
                let theta = PI * (2 * i + 1) as f64 / (2 * ORDER) as f64;
                let alpha = 2.0 * theta.sin();
                let a0 = 1.0 + alpha * k + k * k;
                let b = k * k / a0;
                [
                    b,
                    2.0 * b,
                    b,
                    2.0 * (k * k - 1.0) / a0,
                    (1.0 - alpha * k + k * k) / a0,
                ]
            })
            .collect();
        Some(LowPass {
            sections,
            cutoff,
            rate,
        })
    }

    /// One pass through the sections, each started at rest on its first input
    /// (the steady state of a constant signal, as the filter's gain at 0 Hz is 1).
    fn pass(&self, x: &mut [f64]) {
        for &[b0, b1, b2, a1, a2] in &self.sections {
            let Some(&x0) = x.first() else { return };
            let (mut z1, mut z2) = ((1.0 - b0) * x0, (b2 - a2) * x0);
            for v in x.iter_mut() {
                let input = *v;
                let y = b0 * input + z1;
                z1 = b1 * input - a1 * y + z2;
                z2 = b2 * input - a2 * y;
                *v = y;
            }
        }
    }

    /// Samples the filter needs to settle: four periods of the cut-off (its
    /// slowest pole decays as `exp(−2π f_c sin(π/8) t)`, to 4 % in that time;
    /// padded by as much, the ends it leaves are cut off).
    pub fn settling(&self) -> usize {
        (4.0 * self.rate / self.cutoff).ceil() as usize + 1
    }

    /// `x` filtered forwards and backwards, padded at both ends by its odd
    /// reflection (so that a trend runs on through the ends).
    pub fn zero_phase(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        if n < 2 {
            return x.to_vec();
        }
        // Twice the settling: the transient of the padding's start has died
        // out before the signal's own ends.
        let pad = (2 * self.settling()).min(n - 1);
        let mut y = Vec::with_capacity(n + 2 * pad);
        y.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
        y.extend_from_slice(x);
        y.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
        self.pass(&mut y);
        y.reverse();
        self.pass(&mut y);
        y.reverse();
        y[pad..pad + n].to_vec()
    }
}

/// `(ẋ, ẍ)` of samples `h` apart by central differences (the ends copied from
/// their neighbours: they are cut off anyway).
pub fn derivatives(x: &[f64], h: f64) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    let mut d1 = vec![0.0; n];
    let mut d2 = vec![0.0; n];
    for i in 1..n.saturating_sub(1) {
        d1[i] = (x[i + 1] - x[i - 1]) / (2.0 * h);
        d2[i] = (x[i + 1] - 2.0 * x[i] + x[i - 1]) / (h * h);
    }
    if n >= 3 {
        (d1[0], d2[0]) = (d1[1], d2[1]);
        (d1[n - 1], d2[n - 1]) = (d1[n - 2], d2[n - 2]);
    }
    (d1, d2)
}

/// The default cut-off for angles sampled at `rate`: three times the frequency
/// below which 99 % of the angles' power lies (their linear trend removed),
/// from a spectrum at 400 frequencies up to `rate / 10`, and at most `rate / 10`
/// and at least `rate / 1000`. Motion a robot logs for identification sits well
/// below the encoder noise the differences amplify; three times its band keeps
/// its harmonics.
pub fn default_cutoff(columns: &[Vec<f64>], rate: f64) -> f64 {
    const BINS: usize = 400;
    let top = rate / 10.0;
    let mut power = vec![0.0; BINS];
    for x in columns {
        let n = x.len();
        if n < 4 {
            continue;
        }
        let detrended = detrended(x);
        // Goertzel at each frequency (the sum over a long log is a fine spectrum).
        for (k, p) in power.iter_mut().enumerate() {
            let f = top * (k + 1) as f64 / BINS as f64;
            let w = 2.0 * PI * f / rate;
            let c = 2.0 * w.cos();
            let (mut s1, mut s2) = (0.0, 0.0);
            for &v in &detrended {
                let s = v + c * s1 - s2;
                s2 = s1;
                s1 = s;
            }
            *p += s1 * s1 + s2 * s2 - c * s1 * s2;
        }
    }
    let total: f64 = power.iter().sum();
    if total <= 0.0 {
        return top;
    }
    let mut sum = 0.0;
    let mut band = top;
    for (k, p) in power.iter().enumerate() {
        sum += p;
        if sum >= 0.99 * total {
            band = top * (k + 1) as f64 / BINS as f64;
            break;
        }
    }
    (3.0 * band).clamp(rate / 1000.0, top)
}

/// `x` with its least-squares line removed.
pub(crate) fn detrended(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mean_i = (n.max(1) - 1) as f64 / 2.0;
    let mean_x = x.iter().sum::<f64>() / n.max(1) as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        let di = i as f64 - mean_i;
        sxy += di * (v - mean_x);
        sxx += di * di;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    x.iter()
        .enumerate()
        .map(|(i, v)| v - mean_x - slope * (i as f64 - mean_i))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The filter passes a slow sine unchanged in amplitude and phase, takes
    /// a fast one out, and its differences are the sine's derivatives.
    #[test]
    fn a_slow_sine_passes_and_a_fast_one_does_not() {
        let rate = 1000.0;
        let f = LowPass::butterworth(10.0, rate).unwrap();
        let n = 4000;
        let slow: Vec<f64> = (0..n)
            .map(|i| (2.0 * PI * 1.0 * i as f64 / rate).sin())
            .collect();
        let fast: Vec<f64> = (0..n)
            .map(|i| (2.0 * PI * 200.0 * i as f64 / rate).sin())
            .collect();
        let y = f.zero_phase(&slow);
        let cut = f.settling();
        for i in cut..n - cut {
            assert!(
                (y[i] - slow[i]).abs() < 1e-3,
                "at {i}: {} vs {}",
                y[i],
                slow[i]
            );
        }
        let z = f.zero_phase(&fast);
        // What is left is the ends' reflection (the curvature flips there), at
        // the settling distance from them.
        let worst = z[cut..n - cut].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(worst < 1e-4, "{worst}");
        let middle = z[n / 4..3 * n / 4]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(middle < 1e-9, "{middle}");
        let (d1, d2) = derivatives(&y, 1.0 / rate);
        let w = 2.0 * PI;
        for i in cut..n - cut {
            let t = i as f64 / rate;
            assert!((d1[i] - w * (w * t).cos()).abs() < 1e-2 * w);
            assert!((d2[i] + w * w * (w * t).sin()).abs() < 1e-2 * w * w);
        }
    }

    /// The magnitude at the cut-off is 1/√2 one way, so 1/2 forwards and back.
    #[test]
    fn the_cutoff_halves_the_amplitude_there() {
        let rate = 1000.0;
        let f = LowPass::butterworth(25.0, rate).unwrap();
        let n = 20000;
        let x: Vec<f64> = (0..n)
            .map(|i| (2.0 * PI * 25.0 * i as f64 / rate).sin())
            .collect();
        let y = f.zero_phase(&x);
        let mid = &y[5000..15000];
        let amplitude = mid.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!((amplitude - 0.5).abs() < 1e-3, "{amplitude}");
        assert!(LowPass::butterworth(600.0, rate).is_none());
    }

    #[test]
    fn the_default_cutoff_follows_the_motion() {
        let rate = 1000.0;
        let x: Vec<f64> = (0..40000)
            .map(|i| {
                let t = i as f64 / rate;
                0.3 * (2.0 * PI * 0.5 * t).sin() + 0.2 * (2.0 * PI * 2.0 * t).sin()
            })
            .collect();
        let c = default_cutoff(&[x], rate);
        assert!((5.0..=8.0).contains(&c), "{c}");
    }
}
