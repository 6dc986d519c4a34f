//! How to fix an error from the command line. The core says what went wrong and where, in words
//! that fit any caller; the command line adds the flag that fixes it. This is the one place that
//! does.

use std::error::Error;

use crate::core::formats::band_stack::BandStackError;
use crate::core::formats::envi::EnviError;
use crate::core::formats::exr::ExrError;
use crate::core::formats::npy::NpyError;
use crate::core::pipeline::PipelineError;
use crate::core::render::export::ExportError;
use crate::core::source::SourceError;
use crate::core::streamed::StreamError;

/// A flag and the text that names it, appended to the message as it stands.
type Hint = (&'static str, &'static str);

const FORCE: Hint = ("--force", " (use --force to overwrite)");
const MAX_MEMORY: Hint = ("--max-memory", " (raise it with --max-memory)");
const LAYER: Hint = ("--layer", " (with --layer NAME)");
const WAVELENGTHS: Hint = ("--wavelengths", " (--wavelengths 400:700:10 or a list)");
/// Ends the core's "(give the factor to it)".
const UNITS_SCALE: Hint = ("--units-scale", " with --units-scale F");

/// The error with its whole cause chain, each cause once (a message that already says its
/// source's text is not followed by it again), and the flag hint when one applies (and the message
/// does not name the flag already).
pub fn describe(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1).map(|c| c.to_string()) {
        if !text.contains(&cause) {
            text = format!("{text}: {cause}");
        }
    }
    match e.chain().find_map(hint) {
        Some((flag, hint)) if !text.contains(flag) => format!("{text}{hint}"),
        _ => text,
    }
}

/// The hint for one error of the chain. Transparent wrappers do not appear in the chain on their
/// own, so each wrapper is looked into.
fn hint(cause: &(dyn Error + 'static)) -> Option<Hint> {
    if let Some(e) = cause.downcast_ref::<PipelineError>() {
        return match e {
            PipelineError::Source(e) => source_hint(e),
            _ => None,
        };
    }
    if let Some(e) = cause.downcast_ref::<SourceError>() {
        return source_hint(e);
    }
    if let Some(e) = cause.downcast_ref::<StreamError>() {
        return match e {
            StreamError::Exr(e) => exr_hint(e),
            StreamError::Npy(e) => npy_hint(e),
            _ => None,
        };
    }
    if let Some(e) = cause.downcast_ref::<ExrError>() {
        return exr_hint(e);
    }
    if let Some(e) = cause.downcast_ref::<NpyError>() {
        return npy_hint(e);
    }
    if let Some(e) = cause.downcast_ref::<EnviError>() {
        return envi_hint(e);
    }
    if let Some(e) = cause.downcast_ref::<BandStackError>() {
        return band_stack_hint(e);
    }
    match cause.downcast_ref::<ExportError>() {
        Some(ExportError::Exists(_)) => Some(FORCE),
        _ => None,
    }
}

fn source_hint(e: &SourceError) -> Option<Hint> {
    match e {
        SourceError::MissingWavelengths(_) => Some(WAVELENGTHS),
        SourceError::Exr(e) => exr_hint(e),
        SourceError::Npy(e) => npy_hint(e),
        SourceError::Envi(e) => envi_hint(e),
        SourceError::BandStack(e) => band_stack_hint(e),
        _ => None,
    }
}

fn exr_hint(e: &ExrError) -> Option<Hint> {
    match e {
        ExrError::TooLarge { .. } => Some(MAX_MEMORY),
        ExrError::SeveralLayers { .. } => Some(LAYER),
        _ => None,
    }
}

fn npy_hint(e: &NpyError) -> Option<Hint> {
    matches!(e, NpyError::TooLarge { .. }).then_some(MAX_MEMORY)
}

fn envi_hint(e: &EnviError) -> Option<Hint> {
    match e {
        EnviError::UnknownUnits { .. } => Some(UNITS_SCALE),
        EnviError::TooLarge { .. } => Some(MAX_MEMORY),
        _ => None,
    }
}

fn band_stack_hint(e: &BandStackError) -> Option<Hint> {
    matches!(e, BandStackError::TooLarge { .. }).then_some(MAX_MEMORY)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::exposure::ExposureError;
    use crate::core::readable::OverMemoryLimit;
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
    }
}
