//! Numbers as people read them in messages: `1e30`, not `1000000015047466200000000000000`, and
//! memory sizes in binary units (`15.5 MiB`), the one refusal of a read over its memory limit
//! ([`OverMemoryLimit`]) that every reader gives, and an error with all its causes
//! ([`CauseChain`]), as the command line and the viewer both print it.

use std::fmt;

use thiserror::Error;

/// A number for a message: as Rust's shortest round-trip decimal when 1e-4 ≤ |v| < 1e7 (or 0),
/// else in scientific notation with at most six significant digits.
///
/// Example: `Readable(1e30_f32 as f64)` shows `1e30`; `Readable(15.75)` shows `15.75`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readable(pub f64);

impl fmt::Display for Readable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if !v.is_finite() || v == 0.0 || (1e-4..1e7).contains(&v.abs()) {
            return write!(f, "{v}");
        }
        let text = format!("{v:.5e}");
        let (mantissa, exponent) = text.split_once('e').expect("`{:e}` always writes an exponent");
        let mantissa =
            if mantissa.contains('.') { mantissa.trim_end_matches('0').trim_end_matches('.') } else { mantissa };
        write!(f, "{mantissa}e{exponent}")
    }
}

/// A byte count in binary units with at most one decimal (IEC 80000-13: KiB = 1024 bytes),
/// bytes below 1 KiB.
///
/// Example: `Bytes(16_252_928)` shows `15.5 MiB`; `Bytes(512)` shows `512 bytes`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bytes(pub u64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const UNITS: [&str; 6] = ["KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
        if self.0 < 1024 {
            return write!(f, "{} bytes", self.0);
        }
        let mut value = self.0 as f64 / 1024.0;
        let mut unit = 0;
        while value >= 1024.0 && unit + 1 < UNITS.len() {
            value /= 1024.0;
            unit += 1;
        }
        let text = format!("{value:.1}");
        write!(f, "{} {}", text.strip_suffix(".0").unwrap_or(&text), UNITS[unit])
    }
}

/// A read refused before it allocates: it would hold `needed` bytes, more than `limit`. Each
/// reader's `TooLarge` variant carries it beside the file's path, so all of them read alike.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("the image would need {} of memory, more than the limit of {}", Bytes(*.needed), Bytes(*.limit))]
pub struct OverMemoryLimit {
    /// Bytes the read would hold.
    pub needed: u64,
    /// Bytes it may hold (`--max-memory`, or the viewer's budget).
    pub limit: u64,
}

impl OverMemoryLimit {
    /// `Ok` when `needed` fits `limit`, else the refusal with both figures.
    pub fn check(needed: u64, limit: u64) -> Result<(), OverMemoryLimit> {
        if needed <= limit {
            Ok(())
        } else {
            Err(OverMemoryLimit { needed, limit })
        }
    }
}

/// An error and its causes on one line, `a: b: c`, each cause once: a message that already says
/// its source's text (a `{source}` in its format) is not followed by it again. An I/O error so
/// keeps its operating system's reason ("No such file or directory").
#[derive(Debug, Clone, Copy)]
pub struct CauseChain<'a>(pub &'a (dyn std::error::Error + 'static));

impl fmt::Display for CauseChain<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut text = self.0.to_string();
        let mut cause = self.0.source();
        while let Some(c) = cause {
            let said = c.to_string();
            if !text.contains(&said) {
                text = format!("{text}: {said}");
            }
            cause = c.source();
        }
        f.write_str(&text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_short() {
        let show = |v: f64| Readable(v).to_string();
        assert_eq!(show(f64::from(1e30_f32)), "1e30");
        assert_eq!(show(1e30), "1e30");
        assert_eq!(show(-2.5e-9), "-2.5e-9");
        assert_eq!(show(123_456_789.0), "1.23457e8");
        assert_eq!(show(15.745606422424316), "15.745606422424316");
        assert_eq!(show(64.5), "64.5");
        assert_eq!(show(0.0), "0");
        assert_eq!(show(f64::NAN), "NaN");
        assert_eq!(show(f64::NEG_INFINITY), "-inf");
        assert_eq!(show(f64::MAX), "1.79769e308");
    }

    #[test]
    fn bytes_read_in_binary_units() {
        assert_eq!(Bytes(512).to_string(), "512 bytes");
        assert_eq!(Bytes(1_000_000).to_string(), "976.6 KiB");
        assert_eq!(Bytes(16_252_928).to_string(), "15.5 MiB");
        assert_eq!(Bytes(256 << 20).to_string(), "256 MiB");
        assert_eq!(Bytes(u64::MAX).to_string(), "16 EiB");
    }

    #[test]
    fn a_read_over_its_limit_gives_both_figures_in_binary_units() {
        assert_eq!(OverMemoryLimit::check(8 << 20, 8 << 20), Ok(()));
        let refused = OverMemoryLimit::check(16_252_928, 1_000_000).unwrap_err();
        assert_eq!(refused, OverMemoryLimit { needed: 16_252_928, limit: 1_000_000 });
        assert_eq!(refused.to_string(), "the image would need 15.5 MiB of memory, more than the limit of 976.6 KiB");
    }

    #[derive(Debug, thiserror::Error)]
    #[error("{path}: cannot read the file")]
    struct Unread {
        path: &'static str,
        source: std::io::Error,
    }

    #[derive(Debug, thiserror::Error)]
    #[error("opening: {source}")]
    struct SaysItsSource {
        source: Unread,
    }

    #[test]
    fn a_cause_chain_keeps_the_os_reason_and_says_each_cause_once() {
        let io = std::io::Error::from(std::io::ErrorKind::NotFound);
        let reason = io.to_string();
        let unread = Unread { path: "a.exr", source: io };
        assert_eq!(CauseChain(&unread).to_string(), format!("a.exr: cannot read the file: {reason}"));
        let wrapped = SaysItsSource { source: unread };
        assert_eq!(CauseChain(&wrapped).to_string(), format!("opening: a.exr: cannot read the file: {reason}"));
    }
}
