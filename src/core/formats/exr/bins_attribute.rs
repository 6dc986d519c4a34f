//! The `spectoneBins` header attribute: the exact bin limits of the bands spectone writes.
//!
//! The spectral layout names each band by one wavelength (Fichet et al., JCGT 10(3), 2021, §3.1),
//! so a reader must guess the bins, and spectone's guess (midpoint edges, `Bins::from_centres`)
//! cannot recover bins with gaps or uneven widths, such as [400, 410] and [500, 520]. spectone
//! therefore also writes the limits as text: `lo-hi` per band in nm, ascending, separated by `;`,
//! each number in Rust's shortest round-trip decimal form (`{}`, never an exponent), so the f64
//! limits read back bit for bit: `400-410;500-520`, `380.5-381.25;381.25-382`.

use thiserror::Error;

use crate::core::spectral::bins::{BinError, Bins};

/// Why a `spectoneBins` text declares no bins.
#[derive(Debug, Error, PartialEq)]
pub enum BinsTextError {
    /// An item is not `lo-hi` with two numbers.
    #[error("`{0}` is not a bin `lo-hi` in nm")]
    NotABin(String),
    /// The limits are not valid bins (reversed, overlapping, not finite).
    #[error(transparent)]
    Bins(#[from] BinError),
}

/// The attribute's name.
pub(super) const BINS_ATTRIBUTE: &str = "spectoneBins";

/// The attribute's text for `bins`.
///
/// Example: [400, 410], [500, 520.5] → `400-410;500-520.5`.
pub(super) fn bins_text(bins: &Bins) -> String {
    bins.as_slice().iter().map(|b| format!("{}-{}", b.lo(), b.hi())).collect::<Vec<_>>().join(";")
}

/// The bins an attribute text declares; the message says which part is wrong.
pub(super) fn parse_bins_text(text: &str) -> Result<Bins, BinsTextError> {
    let limits = text.split(';').map(parse_bin).collect::<Result<Vec<_>, BinsTextError>>()?;
    Ok(Bins::from_limits(limits)?)
}

/// `lo-hi`; the separator is the first `-` after the first character, so negative limits
/// (`-5-15`, `-15--5`) parse too.
fn parse_bin(item: &str) -> Result<(f64, f64), BinsTextError> {
    let item = item.trim();
    let bad = || BinsTextError::NotABin(item.to_string());
    let split = item.char_indices().skip(1).find(|&(_, c)| c == '-').map(|(i, _)| i).ok_or_else(bad)?;
    let number = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
    Ok((number(&item[..split])?, number(&item[split + 1..])?))
}

/// A short, readable form for `spectone info`: the bin count, then the first three and the last
/// bin when there are more than six.
///
/// Example: 84 bins of 5 nm from 380 nm → `84 bins (nm): 380-385;385-390;390-395;…;795-800`.
pub(super) fn bins_summary(text: &str) -> Option<String> {
    let bins = parse_bins_text(text).ok()?;
    let items: Vec<&str> = text.split(';').map(str::trim).collect();
    let shown = if items.len() > 6 {
        format!("{};…;{}", items[..3].join(";"), items[items.len() - 1])
    } else {
        items.join(";")
    };
    let n = bins.len();
    Some(format!("{n} bin{} (nm): {shown}", if n == 1 { "" } else { "s" }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bins(limits: &[(f64, f64)]) -> Bins {
        Bins::from_limits(limits.iter().copied()).unwrap()
    }

    #[test]
    fn text_lists_the_limits_and_reads_back_bit_for_bit() {
        assert_eq!(bins_text(&bins(&[(400.0, 410.0), (500.0, 520.5)])), "400-410;500-520.5");
        // 0.1 + 0.2 = 0.30000000000000004 and 1/3 need all 17 significant digits; 1e-7 and 1e21
        // would print with an exponent under `{:e}`, never under `{}`.
        let awkward = bins(&[(1e-7, 0.1 + 0.2), (1.0 / 3.0, 380.123456789), (612.7, 1e21)]);
        let text = bins_text(&awkward);
        assert_eq!(text, "0.0000001-0.30000000000000004;0.3333333333333333-380.123456789;612.7-1000000000000000000000");
        assert_eq!(parse_bins_text(&text), Ok(awkward));
    }

    #[test]
    fn negative_limits_and_spaces_parse() {
        assert_eq!(parse_bins_text("-15--5; -5-15 "), Ok(bins(&[(-15.0, -5.0), (-5.0, 15.0)])));
    }

    #[test]
    fn malformed_text_names_the_bad_bin() {
        for (text, want) in [
            ("400-410;500", "`500` is not a bin `lo-hi` in nm"),
            ("400-410;", "`` is not a bin `lo-hi` in nm"),
            ("400-41O", "`400-41O` is not a bin `lo-hi` in nm"),
            ("410-400", "band 0: [410, 400] nm is empty or reversed"),
            ("400-410;405-420", "bands [400, 410] nm and [405, 420] nm overlap"),
            ("400-inf", "band 0: wavelength inf is not a finite number"),
        ] {
            assert_eq!(parse_bins_text(text).unwrap_err().to_string(), want, "{text}");
        }
    }

    #[test]
    fn summary_counts_and_shortens() {
        let uniform = Bins::uniform(380.0, 800.0, 5.0).unwrap();
        assert_eq!(
            bins_summary(&bins_text(&uniform)).as_deref(),
            Some("84 bins (nm): 380-385;385-390;390-395;…;795-800")
        );
        assert_eq!(bins_summary("500-520").as_deref(), Some("1 bin (nm): 500-520"));
        assert_eq!(bins_summary("500-"), None);
    }
}
