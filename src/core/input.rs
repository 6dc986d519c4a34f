//! Which image to convert: the built-in seed scene, or a file with the options it is opened with.
//!
//! One type for the command line and the viewer, so the seed scene is never a magic path and its
//! name is written in one place ([`Input::name`]).

use std::fmt;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use super::colour::exposure::Exposure;
use super::source::{CubeHolding, OpenOptions, Opened, Source, SourceError};
use super::spectral::scene::SeedScene;

/// The word a command line or Python's `open` writes instead of a path for the seed scene.
pub const SEED_WORD: &str = "seed";

/// An image to open.
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    /// The seed page's analytic scene at this size.
    Seed {
        /// Width and height of the scene.
        size: SeedScene,
    },
    /// A file on disk.
    File {
        /// Where it is.
        path: PathBuf,
        /// Layer, memory limit and `.npy` wavelengths.
        options: OpenOptions,
    },
}

impl Default for Input {
    /// The seed scene at the original page's 512×512.
    fn default() -> Self {
        Input::Seed { size: SeedScene::default() }
    }
}

impl Input {
    /// The input a command line or script names: the seed scene at `size` when there is no path
    /// or the path is [`SEED_WORD`], else the file.
    pub fn named(path: Option<&Path>, size: SeedScene, options: OpenOptions) -> Self {
        match path {
            Some(p) if !Self::names_seed(p) => Input::File { path: p.to_path_buf(), options },
            _ => Input::Seed { size },
        }
    }

    /// Whether a typed path is [`SEED_WORD`].
    pub fn names_seed(path: &Path) -> bool {
        path.as_os_str() == SEED_WORD
    }

    /// A file opened with default options.
    pub fn file(path: impl Into<PathBuf>) -> Self {
        Input::File { path: path.into(), options: OpenOptions::default() }
    }

    /// The same input, its cube left in the file whenever the format allows
    /// ([`CubeHolding::Streamed`]): for jobs that need only XYZ.
    pub fn streamed(self) -> Self {
        match self {
            Input::File { path, options } => {
                Input::File { path, options: OpenOptions { holding: CubeHolding::Streamed, ..options } }
            }
            seed => seed,
        }
    }

    /// The name for windows, messages and PNG metadata: the path, or "seed scene 512x512".
    pub fn name(&self) -> String {
        self.to_string()
    }

    /// Opens the input: the seed scene at 0 EV, or the file by its extension, reporting the
    /// decoded fraction (0…1) of a file to `on_progress`, which may return `Break` to cancel.
    pub fn open(&self, on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>) -> Result<Opened, SourceError> {
        match self {
            Input::Seed { size } => Ok(Opened { source: Source::Seed(*size), exposure: Exposure::NONE }),
            Input::File { path, options } => Opened::open(path, options, on_progress),
        }
    }
}

impl fmt::Display for Input {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Input::Seed { size } => write!(f, "seed scene {}x{}", size.width(), size.height()),
            Input::File { path, .. } => write!(f, "{}", path.display()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        assert_eq!(Input::default().name(), "seed scene 512x512");
        assert_eq!(Input::Seed { size: SeedScene::new(8, 4).unwrap() }.name(), "seed scene 8x4");
        assert_eq!(Input::file("a/b.exr").name(), "a/b.exr");
    }

    #[test]
    fn the_seed_opens_at_zero_ev() {
        let size = SeedScene::new(3, 2).unwrap();
        let opened = Input::Seed { size }.open(&mut |_| ControlFlow::Continue(())).unwrap();
        assert!(matches!(opened.source, Source::Seed(s) if s == size));
        assert_eq!(opened.exposure, Exposure::NONE);
    }
}
