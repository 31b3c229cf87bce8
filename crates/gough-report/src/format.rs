//! Number formatting: significant digits, outward-rounded brackets, seconds.

/// Rounding direction of [`fmt_sig`].
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Round {
    Nearest,
    Down,
    Up,
}

/// `v` with at most `sig` significant digits, rounded as asked; plain
/// decimals for moderate magnitudes, `a.bc × 10ⁿ` otherwise.
pub(crate) fn fmt_sig(v: f64, sig: usize, round: Round) -> String {
    if !v.is_finite() {
        return if v.is_nan() {
            "NaN".into()
        } else if v > 0.0 {
            "∞".into()
        } else {
            "−∞".into()
        };
    }
    if v == 0.0 {
        return "0".into();
    }
    let sig = sig.clamp(1, 17);
    // Nearest rounding through the exact formatter, then one step outward if
    // that moved the value the wrong way.
    let s = format!("{:.*e}", sig - 1, v);
    let (mant, exp) = s.split_once('e').expect("exponent form");
    let mut exp: i32 = exp.parse().expect("exponent");
    let neg = mant.starts_with('-');
    let digits: String = mant.chars().filter(char::is_ascii_digit).collect();
    let mut m: i64 = digits.parse().expect("mantissa digits");
    let back: f64 = s.parse().expect("round trip");
    let step_away = match round {
        Round::Nearest => 0,
        Round::Down if back > v => -1,
        Round::Up if back < v => 1,
        _ => 0,
    };
    if step_away != 0 {
        // Work on |v|: "down" for a negative value is "away from zero".
        m += if neg { -step_away } else { step_away };
    }
    let mut scale = exp - (sig as i32 - 1);
    if m != 0 && m.to_string().len() < sig {
        // Stepped below a power of ten (e.g. 100000 -> 99999): keep `sig` digits.
        m = m * 10 + 9;
        scale -= 1;
    }
    // Value is ±m × 10^scale. Drop trailing zeros.
    while m != 0 && m % 10 == 0 {
        m /= 10;
        scale += 1;
    }
    if m == 0 {
        return "0".into();
    }
    let mdig = m.to_string();
    exp = scale + mdig.len() as i32 - 1;
    let sign = if neg { "−" } else { "" };
    if (-4..6).contains(&exp) {
        let s = if scale >= 0 {
            format!("{mdig}{}", "0".repeat(scale as usize))
        } else {
            let point = mdig.len() as i32 + scale;
            if point > 0 {
                format!("{}.{}", &mdig[..point as usize], &mdig[point as usize..])
            } else {
                format!("0.{}{mdig}", "0".repeat((-point) as usize))
            }
        };
        format!("{sign}{s}")
    } else {
        let mant = if mdig.len() > 1 {
            format!("{}.{}", &mdig[..1], &mdig[1..])
        } else {
            mdig
        };
        format!("{sign}{mant} × 10{}", superscript(exp))
    }
}

fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// `v` to 6 significant digits, rounded to nearest.
pub(crate) fn num(v: f64) -> String {
    fmt_sig(v, 6, Round::Nearest)
}

/// `[lo, hi]` rounded outward to 6 significant digits.
pub(crate) fn bracket(lo: f64, hi: f64) -> String {
    format!(
        "[{}, {}]",
        fmt_sig(lo, 6, Round::Down),
        fmt_sig(hi, 6, Round::Up)
    )
}

/// `v` rounded as asked to 9 decimals (at most 17 significant digits), trailing zeros dropped.
pub(crate) fn fmt_decimals9(v: f64, round: Round) -> String {
    if !v.is_finite() || v == 0.0 {
        return fmt_sig(v, 17, round);
    }
    // Bounded by the clamp before the cast.
    let int_digits = v.abs().log10().floor().clamp(-30.0, 30.0) as i32 + 1;
    let sig = (int_digits + 9).clamp(1, 17) as usize;
    fmt_sig(v, sig, round)
}

/// `[lo, hi]` (mm) rounded outward to 9 decimals: the precision of a certified radius, as
/// `gough msfs` prints it (`[24.999852616, 24.999853601]`).
pub(crate) fn bracket_mm(lo: f64, hi: f64) -> String {
    format!(
        "[{}, {}]",
        fmt_decimals9(lo, Round::Down),
        fmt_decimals9(hi, Round::Up)
    )
}

/// An integer with thin spaces between groups of three digits.
pub(crate) fn count(n: u64) -> String {
    let s = n.to_string();
    // The first group has 1 to 3 digits, the others 3 (ASCII digits: bytes).
    let first = match s.len() % 3 {
        0 => 3,
        r => r,
    };
    let mut o = s[..first].to_string();
    for group in s.as_bytes()[first..].chunks(3) {
        o.push('\u{202f}');
        o.extend(group.iter().map(|&b| char::from(b)));
    }
    o
}

/// A duration to 3 significant digits.
pub(crate) fn seconds(v: f64) -> String {
    format!("{} s", fmt_sig(v, 3, Round::Nearest))
}

/// `(x, y, z)` to 6 significant digits each.
pub(crate) fn point(p: &[f64]) -> String {
    format!(
        "({})",
        p.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", ")
    )
}
