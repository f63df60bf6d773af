//! Numbers as the pictures, plots and the report print them: tick positions and labels, values
//! to a few significant digits.

/// The smallest and largest of the finite `values`; None when none is finite.
pub(crate) fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    lo.is_finite().then_some((lo, hi))
}

/// Round tick values (1, 2 or 5 times a power of ten apart) in [`lo`, `hi`], about `count` of
/// them, and their spacing.
pub(crate) fn ticks(lo: f64, hi: f64, count: usize) -> (Vec<f64>, f64) {
    if hi <= lo || !lo.is_finite() || !hi.is_finite() {
        return (vec![lo], 1.0);
    }
    let raw = (hi - lo) / count.max(1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw * 0.999)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    let values = (first..=last).map(|k| k as f64 * step).collect();
    (values, step)
}

/// A tick value printed with as many decimals as its spacing `step` needs (fixed notation for
/// ordinary magnitudes, scientific for very small or large ones).
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    if v == 0.0 || v.abs() < 1e-9 * step {
        return "0".into();
    }
    let big = v.abs().max(step);
    if step >= 1e-3 && big < 1e5 {
        let decimals = (-(step.log10().floor())).max(0.0) as usize;
        format!("{v:.decimals$}")
    } else {
        scientific(v, 3)
    }
}

/// `v` in scientific notation with at most `digits` decimals in the mantissa, trailing zeros
/// removed (`2.5e-7`, `1e3`).
pub(crate) fn scientific(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) => {
            let mantissa = if mantissa.contains('.') {
                mantissa.trim_end_matches('0').trim_end_matches('.')
            } else {
                mantissa
            };
            format!("{mantissa}e{exponent}")
        }
        None => s,
    }
}

/// `v` to `digits` significant digits: fixed notation between 1e-3 and 1e6, scientific outside
/// (every form parses back as a number).
pub(crate) fn significant(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let exponent = v.abs().log10().floor() as i32;
    if (-3..6).contains(&exponent) {
        let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        scientific(v, digits.saturating_sub(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_labels_short() {
        let (t, step) = ticks(0.0, 1.37, 5);
        assert_eq!(step, 0.5);
        assert_eq!(t, vec![0.0, 0.5, 1.0]);
        let (t, step) = ticks(0.0, 0.83, 6);
        assert_eq!(step, 0.2);
        assert_eq!(
            t.iter().map(|v| tick_label(*v, step)).collect::<Vec<_>>(),
            ["0", "0.2", "0.4", "0.6", "0.8"]
        );
        let (t, step) = ticks(0.0, 3e-7, 3);
        assert_eq!(tick_label(t[1], step), "1e-7");
        assert_eq!(significant(0.123456, 4), "0.1235");
        assert_eq!(significant(1234.4, 3), "1234");
        assert_eq!(significant(2.5e-7, 4), "2.5e-7");
        assert_eq!(significant(-42.0, 4), "-42");
        assert_eq!("2.5e-7".parse::<f64>().unwrap(), 2.5e-7);
    }
}
