//! C `printf` formatting for `Printf` and `Sprintf` (%d %i %u %f %e %g %s %x %o %c %%,
//! with flags, width and precision), written for .geo scripts that print tables.

pub enum Arg<'a> {
    Num(f64),
    Str(&'a str),
}

/// Format `fmt` with `args`. Errors name the problem (too few arguments, bad conversion).
pub fn format(fmt: &str, args: &[Arg<'_>]) -> Result<String, String> {
    let mut out = String::new();
    let mut chars = fmt.chars().peekable();
    let mut next_arg = 0usize;
    while let Some(c) = chars.next() {
        if c != '%' {
            out.push(c);
            continue;
        }
        if chars.peek() == Some(&'%') {
            chars.next();
            out.push('%');
            continue;
        }
        let mut flags = String::new();
        while let Some(&f) = chars.peek() {
            if "-+ 0#".contains(f) {
                flags.push(f);
                chars.next();
            } else {
                break;
            }
        }
        let mut width = String::new();
        while let Some(&d) = chars.peek().filter(|d| d.is_ascii_digit()) {
            width.push(d);
            chars.next();
        }
        let mut precision: Option<usize> = None;
        if chars.peek() == Some(&'.') {
            chars.next();
            let mut p = String::new();
            while let Some(&d) = chars.peek().filter(|d| d.is_ascii_digit()) {
                p.push(d);
                chars.next();
            }
            precision = Some(if p.is_empty() {
                0
            } else {
                p.parse().unwrap_or(usize::MAX)
            });
        }
        // length modifiers are accepted and ignored
        while matches!(chars.peek(), Some('l' | 'h' | 'L' | 'q' | 'j' | 'z')) {
            chars.next();
        }
        let width_value: usize = width.parse().unwrap_or(usize::MAX);
        let too_wide = |n: usize| n > crate::geo::limits::MAX_FORMAT_WIDTH;
        if (!width.is_empty() && too_wide(width_value)) || precision.is_some_and(too_wide) {
            return Err(format!(
                "a width or precision above {} in a % conversion",
                crate::geo::limits::MAX_FORMAT_WIDTH
            ));
        }
        let conv = chars
            .next()
            .ok_or_else(|| "format string ends inside a % conversion".to_string())?;
        let arg = args.get(next_arg).ok_or_else(|| {
            format!(
                "format has more conversions than the {} argument(s) given",
                args.len()
            )
        })?;
        next_arg += 1;
        let spec = Spec {
            left: flags.contains('-'),
            plus: flags.contains('+'),
            space: flags.contains(' '),
            zero: flags.contains('0'),
            alt: flags.contains('#'),
            width: width.parse().unwrap_or(0),
        };
        let body = match (conv, arg) {
            ('s', Arg::Str(s)) => {
                let s = match precision {
                    Some(p) => s.chars().take(p).collect(),
                    None => s.to_string(),
                };
                pad(&spec, String::new(), s, false)
            }
            ('s', Arg::Num(x)) => pad(&spec, String::new(), fmt_g(*x, 6, false), false),
            (_, Arg::Str(_)) => return Err(format!("%{conv} needs a number, got a string")),
            ('d' | 'i' | 'u', Arg::Num(x)) => {
                let v = x.trunc();
                let digits = format!("{}", v.abs() as i128);
                let digits = match precision {
                    Some(p) if digits.len() < p => {
                        format!("{}{digits}", "0".repeat(p - digits.len()))
                    }
                    _ => digits,
                };
                pad(&spec, sign(&spec, v < 0.0), digits, true)
            }
            ('x' | 'X' | 'o', Arg::Num(x)) => {
                let v = x.trunc() as i64;
                let s = match conv {
                    'x' => format!("{v:x}"),
                    'X' => format!("{v:X}"),
                    _ => format!("{v:o}"),
                };
                pad(&spec, String::new(), s, true)
            }
            ('c', Arg::Num(x)) => pad(
                &spec,
                String::new(),
                char::from_u32(*x as u32).unwrap_or('?').to_string(),
                false,
            ),
            ('f' | 'F', Arg::Num(x)) => {
                let s = finite_or(*x, |v| format!("{:.*}", precision.unwrap_or(6), v.abs()));
                pad(
                    &spec,
                    sign(&spec, x.is_sign_negative() && *x != 0.0),
                    s,
                    x.is_finite(),
                )
            }
            ('e' | 'E', Arg::Num(x)) => {
                let s = finite_or(*x, |v| fmt_e(v.abs(), precision.unwrap_or(6)));
                let s = if conv == 'E' { s.to_uppercase() } else { s };
                pad(&spec, sign(&spec, *x < 0.0), s, x.is_finite())
            }
            ('g' | 'G', Arg::Num(x)) => {
                let s = finite_or(*x, |v| fmt_g(v.abs(), precision.unwrap_or(6), spec.alt));
                let s = if conv == 'G' { s.to_uppercase() } else { s };
                pad(&spec, sign(&spec, *x < 0.0), s, x.is_finite())
            }
            _ => return Err(format!("unknown conversion %{conv}")),
        };
        out.push_str(&body);
    }
    Ok(out)
}

struct Spec {
    left: bool,
    plus: bool,
    space: bool,
    zero: bool,
    alt: bool,
    width: usize,
}

fn sign(spec: &Spec, negative: bool) -> String {
    if negative {
        "-".into()
    } else if spec.plus {
        "+".into()
    } else if spec.space {
        " ".into()
    } else {
        String::new()
    }
}

fn finite_or(x: f64, f: impl Fn(f64) -> String) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        "inf".into()
    } else {
        f(x)
    }
}

fn pad(spec: &Spec, sign: String, body: String, numeric: bool) -> String {
    let len = sign.chars().count() + body.chars().count();
    if len >= spec.width {
        return sign + &body;
    }
    let fill = spec.width - len;
    if spec.left {
        sign + &body + &" ".repeat(fill)
    } else if spec.zero && numeric {
        sign + &"0".repeat(fill) + &body
    } else {
        " ".repeat(fill) + &sign + &body
    }
}

/// C's %e for a non-negative finite value: mantissa, 'e', sign, at least two exponent digits.
fn fmt_e(v: f64, prec: usize) -> String {
    let s = format!("{v:.prec$e}");
    let (mant, exp) = s.split_once('e').expect("rust exponent format");
    let exp: i32 = exp.parse().expect("exponent");
    format!("{mant}e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs())
}

/// C's %g for a non-negative finite value.
fn fmt_g(v: f64, prec: usize, alt: bool) -> String {
    let p = if prec == 0 { 1 } else { prec };
    if v == 0.0 {
        return if alt {
            format!("{:.*}", p - 1, 0.0)
        } else {
            "0".into()
        };
    }
    let e_form = format!("{v:.*e}", p - 1);
    let exp: i32 = e_form.split_once('e').unwrap().1.parse().unwrap();
    let s = if exp < -4 || exp >= p as i32 {
        fmt_e(v, p - 1)
    } else {
        format!("{v:.*}", (p as i32 - 1 - exp).max(0) as usize)
    };
    if alt {
        return s;
    }
    // strip trailing zeros of the fraction (and a trailing '.')
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", strip_zeros(m)),
        None => strip_zeros(&s).to_string(),
    }
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(fmt: &str, x: f64) -> String {
        format(fmt, &[Arg::Num(x)]).unwrap()
    }

    #[test]
    fn g_matches_c() {
        assert_eq!(f("%g", 0.1), "0.1");
        assert_eq!(f("%g", 100000.0), "100000");
        assert_eq!(f("%g", 1000000.0), "1e+06");
        assert_eq!(f("%g", 0.0001), "0.0001");
        assert_eq!(f("%g", 0.00001), "1e-05");
        assert_eq!(f("%g", -2.5), "-2.5");
        assert_eq!(f("%g", 3.0), "3");
        assert_eq!(f("%.3g", 1.23456), "1.23");
        assert_eq!(f("%g", 0.0), "0");
        assert_eq!(f("%G", 1e-10), "1E-10");
    }

    #[test]
    fn f_e_d_and_padding() {
        assert_eq!(f("%.2f", 1.23556), "1.24");
        assert_eq!(f("%8.3f|", -1.5), "  -1.500|");
        assert_eq!(f("%-6d|", 42.0), "42    |");
        assert_eq!(f("%05d", 42.0), "00042");
        assert_eq!(f("%e", 12345.678), "1.234568e+04");
        assert_eq!(f("%.1e", 0.000123), "1.2e-04");
        assert_eq!(f("%+d", 3.0), "+3");
        assert_eq!(f("%d", -3.7), "-3");
        assert_eq!(f("100%%: %g", 1.0), "100%: 1");
    }

    #[test]
    fn strings_and_errors() {
        assert_eq!(
            format("%s=%g", &[Arg::Str("lc"), Arg::Num(0.5)]).unwrap(),
            "lc=0.5"
        );
        assert!(format("%g %g", &[Arg::Num(1.0)])
            .unwrap_err()
            .contains("more conversions"));
        assert!(format("%d", &[Arg::Str("x")]).is_err());
    }
}
