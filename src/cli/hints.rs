//! How to fix an error from the command line. The core says what went wrong and where, in words
//! that fit any caller, and which option cures it ([`Fix`], found by `fix_in_chain`); this file
//! renders that fix as the flag to give, and is the one place that does.

use crate::core::fix::{Fix, OpenOption};
use crate::core::pipeline::fix_in_chain;
use crate::core::readable::CauseChain;

/// The error with its whole cause chain, each cause once (a message that already says its
/// source's text is not followed by it again), and the flag that fixes it when one does (and the
/// message does not name the flag already).
pub fn describe(e: &anyhow::Error) -> String {
    let text = CauseChain(&**e).to_string();
    match fix_in_chain(&**e) {
        Some(fix) if !text.contains(&flag(fix)) => format!("{text}{}", hint(fix)),
        _ => text,
    }
}

/// The flag of `fix`: `--max-memory`.
fn flag(fix: Fix) -> String {
    match fix {
        Fix::Open(option) => format!("--{}", option.name()),
        Fix::Overwrite => "--force".to_string(),
    }
}

/// What the message gets appended: the flag in a phrase that says how to use it.
fn hint(fix: Fix) -> String {
    let flag = flag(fix);
    match fix {
        Fix::Open(OpenOption::MaxMemory) => format!(" (raise it with {flag})"),
        Fix::Open(OpenOption::Layer) => format!(" (with {flag} NAME)"),
        Fix::Open(OpenOption::Wavelengths) => format!(" ({flag} 400:700:10 or a list)"),
        // Ends the core's "(give the factor to it)".
        Fix::Open(OpenOption::UnitsScale) => format!(" with {flag} F"),
        Fix::Open(OpenOption::Quantity) => format!(" (with {flag} radiance or reflectance)"),
        Fix::Open(OpenOption::Ortho) => format!(" (with {flag})"),
        Fix::Overwrite => format!(" (use {flag} to overwrite)"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::exposure::ExposureError;
    use crate::core::formats::band_stack::BandStackError;
    use crate::core::formats::envi::EnviError;
    use crate::core::formats::exr::ExrError;
    use crate::core::formats::npy::NpyError;
    use crate::core::pipeline::PipelineError;
    use crate::core::readable::OverMemoryLimit;
    use crate::core::render::export::ExportError;
    use crate::core::source::SourceError;
    use std::path::PathBuf;

    #[test]
    fn hints_are_added_once() {
        let exists = anyhow::Error::from(ExportError::Exists(PathBuf::from("a.png")));
        assert_eq!(describe(&exists), "a.png already exists (use --force to overwrite)");
        let missing = anyhow::Error::from(PipelineError::Source(SourceError::MissingWavelengths("c.npy".into())));
        assert_eq!(
            describe(&missing.context("opening")),
            "opening: c.npy: a .npy cube needs its band wavelengths (--wavelengths 400:700:10 or a list)"
        );
        let npy = NpyError::TooLarge { path: "c.npy".into(), memory: OverMemoryLimit { needed: 10, limit: 5 } };
        let text = describe(&anyhow::Error::from(SourceError::Npy(npy)));
        assert_eq!(text.matches("--max-memory").count(), 1, "{text}");
        let units = EnviError::UnknownUnits { path: "P".into(), units: "DN".into() };
        assert!(describe(&anyhow::Error::from(units)).ends_with("(give the factor to it) with --units-scale F"));
        let stack = BandStackError::TooLarge { path: "t.tif".into(), memory: OverMemoryLimit { needed: 10, limit: 5 } };
        let text = describe(&PipelineError::Source(SourceError::BandStack(stack)).into());
        assert!(text.ends_with(" bytes (raise it with --max-memory)"), "{text}");
        let ev = SourceError::Exposure { path: "e.exr".into(), source: ExposureError(f64::NAN) };
        let text = describe(&anyhow::Error::from(ev).context("opening"));
        assert_eq!(text, "opening: e.exr: attribute `EV`: exposure NaN EV is not a finite number of stops within ±64");
        let other = anyhow::anyhow!("no flag helps here");
        assert_eq!(describe(&other), "no flag helps here");
        let layers = ExrError::SeveralLayers { path: "a.exr".into(), layers: vec!["x".into(), "y".into()] };
        let text = describe(&anyhow::Error::from(layers).context("opening"));
        assert!(text.starts_with("opening: a.exr: several spectral layers") && text.ends_with(" (with --layer NAME)"));
    }

    #[test]
    fn an_io_error_keeps_its_os_reason() {
        let io = std::io::Error::from(std::io::ErrorKind::PermissionDenied);
        let reason = io.to_string();
        let e = ExrError::Io { path: "a.exr".into(), source: io };
        assert_eq!(
            describe(&anyhow::Error::from(SourceError::Exr(e))),
            format!("a.exr: cannot read the file: {reason}")
        );
    }
}
