//! Parameter checks for kinds' `build`. Each returns the message a kind refuses
//! with: the parameter's name, the rule it breaks, the value given, and after `; `
//! what the parameter is for (so that the user knows what to change):
//! `tau_s must be > 0 s (got -1); the lag's time constant`.

/// A number as a message shows it: exactly, but in exponent form when plain digits
/// would run long (`1e308`, not 309 digits; `1e-320`).
pub fn short_number(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-6..1e16).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Text cut to about `max` characters for a message, with how much was left out
/// (`a 2 MB name gave a 2 MB line`).
pub fn shorten(text: &str, max: usize) -> String {
    let n = text.chars().count();
    if n <= max {
        return text.to_string();
    }
    let head: String = text.chars().take(max).collect();
    format!("{head}… ({} more characters)", n - max)
}

/// A message with every run of more than 200 characters without a blank cut short:
/// a 2 MB name in a graph gives a line, not 2 MB.
pub fn shorten_words(message: &str) -> String {
    if message.len() <= 400 && message.split_whitespace().all(|w| w.len() <= 200) {
        return message.to_string();
    }
    let mut out = String::with_capacity(message.len().min(4096));
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        out.push_str(&shorten(word, 200));
        word.clear();
    };
    for c in message.chars() {
        if c.is_whitespace() {
            flush(&mut word, &mut out);
            out.push(c);
        } else {
            word.push(c);
        }
    }
    flush(&mut word, &mut out);
    // And the whole of it: a long value full of blanks still gives a readable message.
    shorten(&out, 4000)
}

/// ` m` for a unit `m`; nothing for the dimensionless unit `1`.
fn unit_suffix(unit: &str) -> String {
    match unit.trim() {
        "" | "1" => String::new(),
        u => format!(" {u}"),
    }
}

/// Refuses NaN and ±∞.
pub fn finite(name: &str, v: f64, role: &str) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!(
            "{name} must be a finite number (got {}); {role}",
            short_number(v)
        ))
    }
}

/// Refuses a vector with a NaN or infinite component.
pub fn finite3(name: &str, v: [f64; 3], role: &str) -> Result<[f64; 3], String> {
    match v.iter().find(|x| !x.is_finite()) {
        None => Ok(v),
        Some(x) => Err(format!("{name} must have finite components (got {x}); {role}")),
    }
}

/// Refuses anything not finite and strictly positive.
pub fn positive(name: &str, v: f64, unit: &str, role: &str) -> Result<f64, String> {
    if v > 0.0 {
        finite(name, v, role)
    } else {
        Err(format!(
            "{name} must be > 0{} (got {}); {role}",
            unit_suffix(unit),
            short_number(v)
        ))
    }
}

/// Refuses anything not finite and at least zero.
pub fn non_negative(name: &str, v: f64, unit: &str, role: &str) -> Result<f64, String> {
    if v >= 0.0 {
        finite(name, v, role)
    } else {
        Err(format!(
            "{name} must be ≥ 0{} (got {}); {role}",
            unit_suffix(unit),
            short_number(v)
        ))
    }
}

/// Refuses anything outside `[lo, hi]` (and NaN).
pub fn within(name: &str, v: f64, lo: f64, hi: f64, unit: &str, role: &str) -> Result<f64, String> {
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        let u = unit_suffix(unit);
        Err(format!(
            "{name} must be within [{lo}, {hi}]{u} (got {}); {role}",
            short_number(v)
        ))
    }
}

/// Refuses a pair whose lower bound is not below its upper bound.
pub fn ordered(lo_name: &str, lo: f64, hi_name: &str, hi: f64) -> Result<(), String> {
    if lo < hi {
        Ok(())
    } else {
        Err(format!(
            "{lo_name} ({lo}) must be below {hi_name} ({hi}); swap them or widen the range"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_words_and_long_messages_are_cut() {
        let long = "a".repeat(1000);
        let m = shorten_words(&format!("component {long} is bad"));
        assert_eq!(
            m,
            format!("component {}… (800 more characters) is bad", "a".repeat(200))
        );
        let many = "word ".repeat(2000);
        assert!(shorten_words(&many).ends_with("… (6000 more characters)"));
        assert_eq!(shorten_words("short: fine"), "short: fine");
        assert_eq!(short_number(1e308), "1e308");
        assert_eq!(short_number(-2.5e-320), "-2.5e-320");
        assert_eq!(short_number(12.5), "12.5");
    }

    #[test]
    fn messages_name_the_rule_the_value_and_the_role() {
        assert_eq!(
            positive("tau_s", -1.0, "s", "the lag's time constant").unwrap_err(),
            "tau_s must be > 0 s (got -1); the lag's time constant"
        );
        assert_eq!(
            positive("tau_s", f64::INFINITY, "s", "the lag's time constant").unwrap_err(),
            "tau_s must be a finite number (got inf); the lag's time constant"
        );
        assert_eq!(
            non_negative("sigma", f64::NAN, "1", "spread").unwrap_err(),
            "sigma must be ≥ 0 (got NaN); spread"
        );
        assert_eq!(non_negative("sigma", 0.0, "m", "spread"), Ok(0.0));
        assert_eq!(
            within("zeta", 2.0, 0.0, 1.0, "1", "damping").unwrap_err(),
            "zeta must be within [0, 1] (got 2); damping"
        );
        assert_eq!(
            ordered("lower", 2.0, "upper", 1.0).unwrap_err(),
            "lower (2) must be below upper (1); swap them or widen the range"
        );
        assert_eq!(
            finite3("p", [0.0, f64::NAN, 1.0], "start").unwrap_err(),
            "p must have finite components (got NaN); start"
        );
    }
}
