//! What a user can change: the options of opening a file (each format lists the ones it reads in
//! `formats::registry`), and, for an error, the one option that cures it ([`Fix`]). The core
//! names the option; the command line renders it as its flag (`cli::hints`), the viewer as the
//! name of its control or start option (`app::worker`).

/// An option of opening a file, as a reader takes it from `source::OpenOptions`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OpenOption {
    /// Which spectral layer of an OpenEXR file.
    Layer,
    /// The band centres of a cube whose file does not record them (or overriding the header's).
    Wavelengths,
    /// Radiance or reflectance, overriding what the file says.
    Quantity,
    /// The factor from an ENVI image's values to W·m⁻²·sr⁻¹·nm⁻¹.
    UnitsScale,
    /// The most memory a read may hold.
    MaxMemory,
    /// Show a product's orthorectified grid (EMIT's GLT) instead of the sensor's.
    Ortho,
}

impl OpenOption {
    /// The name of the command-line option that sets it (`--max-memory`: `cli::info::FileArgs`
    /// asks for it here). The viewer takes the option only at start, from the same command line.
    pub fn name(self) -> &'static str {
        match self {
            OpenOption::Layer => "layer",
            OpenOption::Wavelengths => "wavelengths",
            OpenOption::Quantity => "quantity",
            OpenOption::UnitsScale => "units-scale",
            OpenOption::MaxMemory => "max-memory",
            OpenOption::Ortho => "ortho",
        }
    }
}

/// The change that cures an error: give (or raise) an open option, or allow replacing a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fix {
    /// Give this open option (or raise it: [`OpenOption::MaxMemory`]).
    Open(OpenOption),
    /// Allow an existing output file to be replaced.
    Overwrite,
}
