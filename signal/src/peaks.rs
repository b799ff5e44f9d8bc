//! The prominent peaks of a spectrum in a band, as the sweeps' `psd_peaks` metric reads them:
//! local maxima (a flat top counts once, at its middle) whose topographic prominence is at
//! least a share of the band's maximum. The same rules as `scipy.signal.find_peaks` with
//! `prominence`, so that the engine can answer with the peaks instead of the whole curve, and
//! the fmpy cross-check, which finds them in Python, reads the same ones.

/// The peaks `(frequency, value)` of `density` over `frequency_hz` within `[lo, hi]` Hz, lowest
/// frequency first, whose prominence is at least `share` times the band's maximum. The band's
/// own ends are never peaks; a band of fewer than three samples has none.
pub fn prominent(frequency_hz: &[f64], density: &[f64], (lo, hi): (f64, f64), share: f64) -> Vec<(f64, f64)> {
    let inside: Vec<usize> = (0..frequency_hz.len().min(density.len()))
        .filter(|&i| frequency_hz[i] >= lo && frequency_hz[i] <= hi)
        .collect();
    let x: Vec<f64> = inside.iter().map(|&i| density[i]).collect();
    if x.len() < 3 {
        return Vec::new();
    }
    let threshold = share * x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    local_maxima(&x)
        .into_iter()
        .filter(|&peak| prominence(&x, peak) >= threshold)
        .map(|peak| (frequency_hz[inside[peak]], x[peak]))
        .collect()
}

/// The local maxima of `x`: a sample (or the middle of a run of equal samples, rounded down)
/// higher than its neighbours on both sides; the first and last sample are never one.
fn local_maxima(x: &[f64]) -> Vec<usize> {
    let mut peaks = Vec::new();
    let mut i = 1;
    while i + 1 < x.len() {
        if x[i - 1] < x[i] {
            let mut ahead = i + 1;
            while ahead + 1 < x.len() && x[ahead] == x[i] {
                ahead += 1;
            }
            if x[ahead] < x[i] {
                peaks.push((i + ahead - 1) / 2);
                i = ahead;
            }
        }
        i += 1;
    }
    peaks
}

/// How far the peak stands above the higher of the two lowest points reached on each side
/// before the curve rises above the peak (or ends).
fn prominence(x: &[f64], peak: usize) -> f64 {
    let top = x[peak];
    let left = x[..=peak].iter().rev().take_while(|&&v| v <= top).fold(top, |m, &v| m.min(v));
    let right = x[peak..].iter().take_while(|&&v| v <= top).fold(top, |m, &v| m.min(v));
    top - left.max(right)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The indices of the peaks of `x` (sampled at 0, 1, 2 … Hz, the whole curve as the band).
    fn peaks(x: &[f64], share: f64) -> Vec<usize> {
        let f: Vec<f64> = (0..x.len()).map(|i| i as f64).collect();
        prominent(&f, x, (0.0, f64::INFINITY), share).into_iter().map(|(f, _)| f as usize).collect()
    }

    /// Expected indices as `scipy.signal.find_peaks(x, prominence=share * x.max())` (scipy 1.x)
    /// gives them: isolated peaks, flat tops, a peak lower than its neighbour's shoulder,
    /// nothing at the ends, nothing on a monotone curve.
    #[test]
    fn the_peaks_are_scipys() {
        let cases: [(&[f64], f64, &[usize]); 9] = [
            (&[0., 1., 0., 2., 0., 3., 0.], 0.0, &[1, 3, 5]),
            (&[0., 1., 0., 2., 0., 3., 0.], 0.5, &[3, 5]),
            (&[1., 3., 3., 3., 1., 2., 2., 0., 5., 4., 4., 5., 1.], 0.0, &[2, 5, 8, 11]),
            (&[1., 3., 3., 3., 1., 2., 2., 0., 5., 4., 4., 5., 1.], 0.3, &[2, 8, 11]),
            (&[1., 3., 3., 3., 1., 2., 2., 0., 5., 4., 4., 5., 1.], 0.5, &[8, 11]),
            (&[0., 5., 1., 4., 2., 3., 0.], 0.3, &[1, 3]),
            (&[3., 2., 1., 2., 3.], 0.0, &[]),
            (&[0., 2., 2., 1., 2., 2., 0.], 0.5, &[1, 4]),
            (&[0., 1., 2., 3., 4.], 0.0, &[]),
        ];
        for (x, share, expected) in cases {
            assert_eq!(peaks(x, share), expected, "{x:?} at {share}");
        }
    }

    /// Only the band counts: its maximum sets the threshold and its ends are not peaks.
    #[test]
    fn the_band_cuts_the_curve() {
        let f = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        let x = [0.0, 9.0, 0.0, 2.0, 0.0, 3.0, 0.0];
        assert_eq!(prominent(&f, &x, (2.5, 7.0), 0.5), vec![(4.0, 2.0), (6.0, 3.0)]);
        assert!(prominent(&f, &x, (2.0, 7.0), 0.5).is_empty(), "the band's 9, at its end, sets the threshold");
        assert_eq!(prominent(&f, &x, (1.0, 7.0), 0.5), vec![(2.0, 9.0)]);
        assert!(prominent(&f, &x, (3.0, 4.0), 0.0).is_empty(), "two samples");
    }
}
