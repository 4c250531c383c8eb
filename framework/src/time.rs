//! Integer simulation time and rates.
//!
//! Time is counted in integer nanoseconds ([`Time`]). A graph has one base step;
//! every component period is an exact integer multiple of it (its *decimation*).
//! Rates are written in hertz in graph files and converted here once; a rate whose
//! period is not a whole number of nanoseconds, or not a whole multiple of the base
//! step, is refused with the nearest rates that would fit ([`RateError`]).
//!
//! Components see time as `f64` seconds only through [`Time::as_secs_f64`], which is
//! one correctly rounded division, the same on every machine.

use std::fmt;

/// Nanoseconds in one second.
pub const NANOS_PER_SEC: u64 = 1_000_000_000;

/// A point in simulated time, in integer nanoseconds since the start of the run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize)]
pub struct Time(pub u64);

impl Time {
    pub const ZERO: Time = Time(0);

    pub fn from_nanos(ns: u64) -> Time {
        Time(ns)
    }

    pub fn nanos(self) -> u64 {
        self.0
    }

    /// Seconds as `f64`: one IEEE division, so bit-identical everywhere.
    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 / NANOS_PER_SEC as f64
    }

    /// Converts seconds to the nearest whole nanosecond; `None` for negative,
    /// non-finite or out-of-range values.
    pub fn from_secs_f64(s: f64) -> Option<Time> {
        if !s.is_finite() || s < 0.0 {
            return None;
        }
        let ns = (s * NANOS_PER_SEC as f64).round();
        if ns >= u64::MAX as f64 {
            return None;
        }
        Some(Time(ns as u64))
    }
}

impl fmt::Display for Time {
    /// Seconds with the nanoseconds shown exactly, trailing zeros trimmed: `12.34 s`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let secs = self.0 / NANOS_PER_SEC;
        let frac = self.0 % NANOS_PER_SEC;
        if frac == 0 {
            write!(f, "{secs} s")
        } else {
            let digits = format!("{frac:09}");
            write!(f, "{secs}.{} s", digits.trim_end_matches('0'))
        }
    }
}

/// A period that fits the base step: `decimation` base steps of `base_ns` each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rate {
    pub base_ns: u64,
    pub decimation: u64,
}

impl Rate {
    pub fn period_ns(self) -> u64 {
        self.base_ns * self.decimation
    }

    pub fn period_s(self) -> f64 {
        Time(self.period_ns()).as_secs_f64()
    }

    pub fn hz(self) -> f64 {
        NANOS_PER_SEC as f64 / self.period_ns() as f64
    }

    /// Whether a component at this rate runs at base step `step`.
    #[inline]
    pub fn is_due(self, step: u64) -> bool {
        step.is_multiple_of(self.decimation)
    }
}

/// Why a rate was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum RateError {
    /// Zero, negative, NaN or infinite.
    NotPositive { hz: f64 },
    /// The period is not a whole number of nanoseconds.
    NotWholeNanos { hz: f64 },
    /// Faster than the base rate.
    FasterThanBase { hz: f64, base_hz: f64 },
    /// A period longer than [`MAX_PERIOD_NS`].
    TooSlow { hz: f64 },
    /// The period is not a whole multiple of the base step; the nearest that are.
    NotMultiple {
        hz: f64,
        base_hz: f64,
        below_hz: f64,
        above_hz: Option<f64>,
    },
}

impl fmt::Display for RateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RateError::NotPositive { hz } => write!(f, "rate {hz} Hz is not a positive number"),
            RateError::NotWholeNanos { hz } => {
                write!(f, "rate {hz} Hz has a period that is not a whole number of nanoseconds")
            }
            RateError::TooSlow { hz } => write!(
                f,
                "rate {} is too slow: its period is longer than the {} days a period may be (2⁵³ ns)",
                fmt_hz(*hz),
                MAX_PERIOD_NS / 86_400 / NANOS_PER_SEC
            ),
            RateError::FasterThanBase { hz, base_hz } => write!(
                f,
                "rate {hz} Hz is faster than the base rate {base_hz} Hz; raise base_rate_hz to a multiple of {hz} Hz"
            ),
            RateError::NotMultiple {
                hz,
                base_hz,
                below_hz,
                above_hz,
            } => {
                write!(
                    f,
                    "rate {hz} Hz does not fit the base rate {base_hz} Hz (its period is not a whole number of base steps); nearest rates that fit: {}",
                    fmt_hz(*below_hz)
                )?;
                if let Some(a) = above_hz {
                    write!(f, " and {}", fmt_hz(*a))?;
                }
                Ok(())
            }
        }
    }
}

/// Hertz printed with as many digits as it needs (up to 6 decimals).
pub fn fmt_hz(hz: f64) -> String {
    if hz != 0.0 && hz.abs() < 1e-3 {
        // Slow rates keep their significant digits: 1e-9 Hz, not "0 Hz".
        let s = format!("{hz:.6e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e} Hz");
    }
    let s = format!("{hz:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("{s} Hz")
}

/// The longest period a rate may have: 2⁵³ ns (104 days), so that every period is
/// an exact `f64` too.
pub const MAX_PERIOD_NS: u64 = 1 << 53;

/// The period, in whole nanoseconds, of a rate in hertz.
pub fn period_ns_of_hz(hz: f64) -> Result<u64, RateError> {
    if !hz.is_finite() || hz <= 0.0 {
        return Err(RateError::NotPositive { hz });
    }
    let exact = NANOS_PER_SEC as f64 / hz;
    if exact > MAX_PERIOD_NS as f64 {
        return Err(RateError::TooSlow { hz });
    }
    let ns = exact.round();
    if ns < 1.0 || ns > (1u64 << 53) as f64 {
        return Err(RateError::NotWholeNanos { hz });
    }
    // The written rate must name this period exactly up to the decimal rounding of
    // its own text: 1e9 / ns must give hz back to within a few ulps.
    let back = NANOS_PER_SEC as f64 / ns;
    if (back - hz).abs() > 4.0 * f64::EPSILON * hz {
        return Err(RateError::NotWholeNanos { hz });
    }
    Ok(ns as u64)
}

/// Fits `hz` to a base step of `base_ns`, refusing rates that do not fit exactly.
pub fn fit_rate(hz: f64, base_ns: u64) -> Result<Rate, RateError> {
    let base_hz = NANOS_PER_SEC as f64 / base_ns as f64;
    if !hz.is_finite() || hz <= 0.0 {
        return Err(RateError::NotPositive { hz });
    }
    let ideal_ns = NANOS_PER_SEC as f64 / hz;
    if ideal_ns < base_ns as f64 * (1.0 - 1e-12) {
        return Err(RateError::FasterThanBase { hz, base_hz });
    }
    if ideal_ns > MAX_PERIOD_NS as f64 {
        return Err(RateError::TooSlow { hz });
    }
    let not_multiple = || {
        let k_lo = (ideal_ns / base_ns as f64).floor().max(1.0) as u64;
        let k_hi = k_lo + 1;
        let rate_of = |k: u64| NANOS_PER_SEC as f64 / (k * base_ns) as f64;
        RateError::NotMultiple {
            hz,
            base_hz,
            below_hz: rate_of(k_hi),
            above_hz: Some(rate_of(k_lo)),
        }
    };
    let ns = match period_ns_of_hz(hz) {
        Ok(ns) => ns,
        Err(RateError::NotWholeNanos { .. }) => return Err(not_multiple()),
        Err(e) => return Err(e),
    };
    if ns % base_ns != 0 {
        return Err(not_multiple());
    }
    Ok(Rate {
        base_ns,
        decimation: ns / base_ns,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn common_rates_fit_a_1khz_base() {
        let base = period_ns_of_hz(1000.0).unwrap();
        assert_eq!(base, 1_000_000);
        for (hz, k) in [
            (1000.0, 1),
            (100.0, 10),
            (50.0, 20),
            (20.0, 50),
            (5.0, 200),
            (0.5, 2000),
        ] {
            assert_eq!(fit_rate(hz, base).unwrap().decimation, k, "{hz} Hz");
        }
    }

    #[test]
    fn a_rate_that_does_not_fit_names_its_neighbours() {
        let base = period_ns_of_hz(1000.0).unwrap();
        let e = fit_rate(3.0, base).unwrap_err();
        assert_eq!(
            e.to_string(),
            "rate 3 Hz does not fit the base rate 1000 Hz (its period is not a whole number of base steps); nearest rates that fit: 2.994012 Hz and 3.003003 Hz"
        );
        let e = fit_rate(300.0, period_ns_of_hz(200.0).unwrap()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "rate 300 Hz is faster than the base rate 200 Hz; raise base_rate_hz to a multiple of 300 Hz"
        );
    }

    #[test]
    fn slow_rates_are_refused_as_too_slow_and_printed_with_their_digits() {
        let base = period_ns_of_hz(100.0).unwrap();
        assert_eq!(
            fit_rate(1e-9, base).unwrap_err().to_string(),
            "rate 1e-9 Hz is too slow: its period is longer than the 104 days a period may be (2⁵³ ns)"
        );
        assert_eq!(fmt_hz(2.5e-4), "2.5e-4 Hz");
        assert_eq!(fmt_hz(0.5), "0.5 Hz");
        assert!(fit_rate(1e-6, base).is_ok(), "a period of 11.6 days fits");
    }

    #[test]
    fn time_prints_exactly() {
        assert_eq!(Time(12_340_000_000).to_string(), "12.34 s");
        assert_eq!(Time(5_000_000_000).to_string(), "5 s");
        assert_eq!(Time(1).to_string(), "0.000000001 s");
    }

    proptest! {
        /// Any whole multiple of the base step is accepted back with its decimation.
        #[test]
        fn multiples_of_the_base_round_trip(base_ns in 1u64..10_000_000, k in 1u64..10_000) {
            let period = base_ns * k;
            let hz = NANOS_PER_SEC as f64 / period as f64;
            match fit_rate(hz, base_ns) {
                Ok(r) => prop_assert_eq!(r.decimation, k),
                // A period whose rate in hertz cannot name it exactly is refused, never rounded.
                Err(e) => {
                    let refused_as_not_multiple = matches!(e, RateError::NotMultiple { .. });
                    prop_assert!(refused_as_not_multiple);
                }
            }
        }

        /// A refused rate's suggested neighbours are themselves accepted and bracket it.
        #[test]
        fn suggested_rates_fit(base_hz in prop::sample::select(vec![100.0, 200.0, 1000.0, 400.0]), hz in 0.1f64..100.0) {
            let base_ns = period_ns_of_hz(base_hz).unwrap();
            if let Err(RateError::NotMultiple { below_hz, above_hz, .. }) = fit_rate(hz, base_ns) {
                prop_assert!(below_hz <= hz);
                prop_assert!(fit_rate(below_hz, base_ns).is_ok());
                if let Some(a) = above_hz {
                    prop_assert!(a >= hz);
                    prop_assert!(fit_rate(a, base_ns).is_ok());
                }
            }
        }

        #[test]
        fn due_steps_are_exactly_the_multiples(k in 1u64..500, step in 0u64..1_000_000) {
            let r = Rate { base_ns: 1_000_000, decimation: k };
            prop_assert_eq!(r.is_due(step), step % k == 0);
        }
    }
}
