//! Which option cures an error of the pipeline, wherever in its cause chain the error that knows
//! sits: each core error says its own [`Fix`]; this is the one walk over a chain that asks them
//! (the command line's hint and the viewer's message both come from it).

use std::error::Error;

use super::{PipelineError, XyzError};
use crate::core::fix::Fix;
use crate::core::formats::band_stack::BandStackError;
use crate::core::formats::envi::EnviError;
use crate::core::formats::exr::ExrError;
use crate::core::formats::npy::NpyError;
use crate::core::render::export::ExportError;
use crate::core::source::SourceError;
use crate::core::streamed::StreamError;

impl PipelineError {
    /// The option that cures this error, if one does.
    pub fn fix(&self) -> Option<Fix> {
        match self {
            PipelineError::Source(e) => e.fix(),
            PipelineError::Xyz(e) => e.fix(),
            PipelineError::Write(e) => e.fix(),
            PipelineError::Tone(_) | PipelineError::WhiteBalance(_) | PipelineError::Cancelled => None,
        }
    }
}

impl XyzError {
    /// The option that cures this error, if one does.
    pub fn fix(&self) -> Option<Fix> {
        match self {
            XyzError::Stream(e) => e.fix(),
            _ => None,
        }
    }
}

/// The first fix any error of `error`'s cause chain names. Transparent wrappers do not appear in
/// a chain on their own, so each error is asked as the type it is.
pub fn fix_in_chain(error: &(dyn Error + 'static)) -> Option<Fix> {
    let mut cause = Some(error);
    while let Some(e) = cause {
        if let Some(fix) = fix_of(e) {
            return Some(fix);
        }
        cause = e.source();
    }
    None
}

/// The fix of one error, when it is a core error that can name one.
fn fix_of(e: &(dyn Error + 'static)) -> Option<Fix> {
    if let Some(e) = e.downcast_ref::<PipelineError>() {
        return e.fix();
    }
    if let Some(e) = e.downcast_ref::<SourceError>() {
        return e.fix();
    }
    if let Some(e) = e.downcast_ref::<XyzError>() {
        return e.fix();
    }
    if let Some(e) = e.downcast_ref::<StreamError>() {
        return e.fix();
    }
    if let Some(e) = e.downcast_ref::<ExrError>() {
        return e.fix();
    }
    if let Some(e) = e.downcast_ref::<NpyError>() {
        return e.fix();
    }
    if let Some(e) = e.downcast_ref::<EnviError>() {
        return e.fix();
    }
    if let Some(e) = e.downcast_ref::<BandStackError>() {
        return e.fix();
    }
    e.downcast_ref::<ExportError>().and_then(ExportError::fix)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::fix::OpenOption;
    use crate::core::readable::OverMemoryLimit;

    #[test]
    fn each_reader_names_the_option_that_cures_it_through_every_wrapper() {
        let memory = OverMemoryLimit { needed: 10, limit: 5 };
        let too_large = BandStackError::TooLarge { path: "t.tif".into(), memory };
        let wrapped = PipelineError::Source(SourceError::BandStack(too_large));
        assert_eq!(fix_in_chain(&wrapped), Some(Fix::Open(OpenOption::MaxMemory)));
        let layers = ExrError::SeveralLayers { path: "a.exr".into(), layers: vec!["a".into(), "b".into()] };
        assert_eq!(fix_in_chain(&SourceError::Exr(layers)), Some(Fix::Open(OpenOption::Layer)));
        let units = EnviError::UnknownUnits { path: "s.hdr".into(), units: "DN".into() };
        assert_eq!(fix_in_chain(&units), Some(Fix::Open(OpenOption::UnitsScale)));
        let missing = PipelineError::Source(SourceError::MissingWavelengths("c.npy".into()));
        assert_eq!(fix_in_chain(&missing), Some(Fix::Open(OpenOption::Wavelengths)));
        let whole = StreamError::NeedsWholeCube { path: "c.npy".into(), what: "convert", needed: 10, limit: 5 };
        assert_eq!(fix_in_chain(&XyzError::Stream(whole)), Some(Fix::Open(OpenOption::MaxMemory)));
        assert_eq!(fix_in_chain(&ExportError::Exists("a.png".into())), Some(Fix::Overwrite));
        assert_eq!(fix_in_chain(&PipelineError::Cancelled), None);
        assert_eq!(fix_in_chain(&SourceError::UnsupportedFormat("a.txt".into())), None);
    }

    #[derive(Debug, thiserror::Error)]
    #[error("opening the reference")]
    struct Context {
        source: PipelineError,
    }

    #[test]
    fn a_fix_below_a_context_is_found() {
        let npy = NpyError::TooLarge { path: "c.npy".into(), memory: OverMemoryLimit { needed: 10, limit: 5 } };
        let e = Context { source: PipelineError::Source(SourceError::Npy(npy)) };
        assert_eq!(fix_in_chain(&e), Some(Fix::Open(OpenOption::MaxMemory)));
    }
}
