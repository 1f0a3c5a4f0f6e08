//! A metric's value as the tables show it, in the report and in the comparison's
//! Markdown.

/// A metric as the report shows it: whole numbers and numbers of at most 4
/// significant digits as they are,
/// others with 4 significant digits, in scientific notation below 1e-3 and from
/// 1e6.
pub fn format_value(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    // No "-0".
    let x = x + 0.0;
    let plain = format!("{x}");
    if x == x.trunc() && x.abs() < 1e9 {
        return plain;
    }
    if x.abs() < 1e-3 || x.abs() >= 1e6 {
        return format!("{x:.3e}");
    }
    let significant = plain
        .trim_start_matches(['-', '0', '.'])
        .replace('.', "")
        .len();
    if significant <= 4 {
        return plain;
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    format!("{x:.digits$}")
}

#[cfg(test)]
mod tests {
    use super::format_value;

    #[test]
    fn values_keep_four_significant_digits() {
        assert_eq!(format_value(3.0), "3");
        assert_eq!(format_value(0.145790), "0.1458");
        assert_eq!(format_value(52.68342), "52.68");
        assert_eq!(format_value(8.03e-13), "8.030e-13");
        assert_eq!(format_value(0.001), "0.001");
        assert_eq!(format_value(-2.5), "-2.5");
        assert_eq!(format_value(7.0600000000000005), "7.060");
        assert_eq!(format_value(-0.0), "0");
    }
}
