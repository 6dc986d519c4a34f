//! The look options: every flag that sets what is shown, defined once for `render`, `table`,
//! `compare` and the viewer (`spectone [FILE] --k 0.05 --gamut oklch`).
//!
//! Three clap structs, by the stage they set: [`SpectralArgs`] decides XYZ (it sits in
//! `InputArgs`, so `xyz` and `convert` take it too), [`LookArgs`] the display stages, [`KArgs`]
//! one k (`table` takes a list instead). A subcommand flattens them and gets every option at
//! once; the viewer flattens the same three in `Cli`, and [`typed`] keeps what was typed as a
//! `core::look::Look`, which the viewer applies to its controls for one run.
//!
//! **How to add a look option** (issue 26):
//! 1. a field in the struct of its stage here, with its doc line (the help text) and default;
//!    `render`, `table`, `compare` and the viewer all take it from then on;
//! 2. the field of the same name in `core::look::Look`, and one line in [`typed`];
//! 3. its use in the subcommands (`SpectralArgs::options` or `LookArgs::settings` when it is part
//!    of `XyzOptions` or `DisplaySettings`), and one line in `app::state::ViewState::apply_look`
//!    for the viewer's control;
//! 4. a case in `tests/gui_look.rs`, which opens the viewer with every look option.

use clap::parser::ValueSource;
use clap::{ArgMatches, Args};

use super::parse;
use crate::core::colour::adaptation::{Adaptation, Cat};
use crate::core::colour::colorspace::Primaries;
use crate::core::colour::dichromacy::DichromacyModel;
use crate::core::colour::exposure::Exposure;
use crate::core::colour::gamut::GamutStrategy;
use crate::core::colour::tonemap::{ToneK, DEFAULT_KEY};
use crate::core::colour::transfer::Transfer;
use crate::core::colour::vision::Vision;
use crate::core::colour::white_balance::{WhiteBalance, WhiteBalanceError};
use crate::core::look::{KChoice, Look};
use crate::core::pipeline::XyzOptions;
use crate::core::render::display::DisplaySettings;
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::illuminant::Illuminant;
use crate::core::spectral::method::IntegrationMethod;

/// What decides XYZ.
#[derive(Debug, Clone, Args)]
pub struct SpectralArgs {
    /// Colour-matching functions: 1931 (2°), 1964 (10°) or 2015 (2°).
    #[arg(long, default_value_t = Observer::Cie1931)]
    pub observer: Observer,
    /// Light for reflectance images: d50, d55, d65, d75, d:CCT (daylight, 4000–25000 K), a,
    /// planck:KELVIN, e, f1…f12, led-b1…b5, led-bh1, led-rgb1, led-v1, led-v2, or a
    /// wavelength,value FILE.csv.
    #[arg(long, default_value_t = Illuminant::D65)]
    pub illuminant: Illuminant,
    /// How spectral bins become XYZ: exact (reference), exact-f32, midpoint, riemann5, riemann10,
    /// wyman-multi, wyman-single (see `spectone accuracy`).
    #[arg(long, default_value_t = IntegrationMethod::Exact)]
    pub method: IntegrationMethod,
    /// See as a colour-deficient observer: protan, deutan or tritan, optionally :SEVERITY from 0
    /// (normal) to 1 (dichromat, the default), e.g. deutan:0.6. Spectra are integrated against
    /// the CIE 2006 cone fundamentals; colour images go through the matrix path (docs/colour.md).
    #[arg(long, value_name = "KIND[:SEVERITY]")]
    pub vision: Option<Vision>,
    /// The dichromat's model for --vision: brettel (1997, two half-planes) or vienot (1999, one
    /// plane).
    #[arg(long, default_value_t = DichromacyModel::Brettel1997, requires = "vision")]
    pub vision_model: DichromacyModel,
}

impl SpectralArgs {
    /// The core's options.
    pub fn options(&self) -> XyzOptions {
        XyzOptions {
            observer: self.observer,
            illuminant: self.illuminant.clone(),
            method: self.method,
            vision: self.vision.map(|v| Vision { model: self.vision_model, ..v }),
        }
    }
}

/// The display stages' options (everything after XYZ except k).
#[derive(Debug, Clone, Args)]
pub struct LookArgs {
    /// Gamut handling.
    #[arg(long, default_value_t = GamutStrategy::Clamp)]
    pub gamut: GamutStrategy,
    /// RGB primaries: seed (the page's matrix, white E) or srgb (Rec.709, D65).
    #[arg(long, default_value_t = Primaries::Seed)]
    pub primaries: Primaries,
    /// Encoding: linear (v·255, as the page did) or srgb (the sRGB curve).
    #[arg(long, default_value_t = Transfer::Linear)]
    pub transfer: Transfer,
    /// Exposure in stops before the tone map (XYZ × 2^EV); default: the file's `EV` attribute,
    /// 0 when it has none. `--exposure 0` shows the file unexposed.
    #[arg(long, value_name = "EV", allow_hyphen_values = true, value_parser = parse::exposure)]
    pub exposure: Option<Exposure>,
    /// Key for `--k auto` (Reinhard 2002): the grey the log-average luminance maps to.
    #[arg(long, default_value_t = DEFAULT_KEY, value_parser = parse::positive)]
    pub key: f64,
    /// Chromatic adaptation to the primaries' white: none, von-kries (the observer's cones),
    /// bradford (ICC's, the default) or cat16 (CIECAM16's). Reflective images adapt from their
    /// illuminant's white; emissive ones only with --white-balance.
    #[arg(long, default_value_t = Cat::Bradford)]
    pub adapt: Cat,
    /// What is white in the image: an illuminant (d50, f11, planck:3200, …), a chromaticity x,y
    /// (0.3457,0.3585), a pixel COL,ROW or a region COL,ROW,COL,ROW. Default: the illuminant's
    /// white for reflective images, none for emissive ones.
    #[arg(long, value_name = "WHITE")]
    pub white_balance: Option<WhiteBalance>,
}

impl LookArgs {
    /// The exposure to show: `--exposure`, else the file's.
    pub fn exposure(&self, file: Exposure) -> Exposure {
        self.exposure.unwrap_or(file)
    }

    /// Display settings for a resolved k and exposure (an illuminant's white balance is its
    /// white for `observer`).
    pub fn settings(
        &self,
        k: ToneK,
        exposure: Exposure,
        observer: Observer,
    ) -> Result<DisplaySettings, WhiteBalanceError> {
        let white_balance = self.white_balance.as_ref().map(|w| w.for_observer(observer)).transpose()?;
        Ok(DisplaySettings {
            k,
            exposure,
            primaries: self.primaries,
            gamut: self.gamut,
            transfer: self.transfer,
            adaptation: Adaptation { cat: self.adapt, white_balance, source_white: None },
        })
    }
}

/// The tone-map parameter of one image (`render`, `compare`, the viewer; `table` takes a list).
#[derive(Debug, Clone, Args)]
pub struct KArgs {
    /// Tone-map parameter: a positive number, or `auto` (key / log-average luminance).
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    pub k: KChoice,
}

/// The help heading of the look options in every subcommand.
const HEADING: &str = "Look";

/// Their heading in the viewer's help, which shows no defaults: without an option the viewer
/// opens at its saved settings.
const VIEWER_HEADING: &str = "Look (sets the viewer's controls for this run; default: the saved settings)";

/// `Some(field)` when the option named like the field (clap's id) was typed.
macro_rules! given {
    ($matches:expr, $args:expr, $field:ident) => {
        typed_here($matches, stringify!($field)).then(|| $args.$field.clone())
    };
}

/// The look options typed on the command line `matches` parsed (one line per option); the
/// defaults of the others are left out, so the viewer keeps its saved choice there.
pub fn typed(matches: &ArgMatches, xyz: &SpectralArgs, k: &KArgs, look: &LookArgs) -> Look {
    Look {
        k: given!(matches, k, k),
        key: given!(matches, look, key),
        exposure: look.exposure,
        gamut: given!(matches, look, gamut),
        primaries: given!(matches, look, primaries),
        transfer: given!(matches, look, transfer),
        adapt: given!(matches, look, adapt),
        white_balance: look.white_balance.clone(),
        observer: given!(matches, xyz, observer),
        illuminant: given!(matches, xyz, illuminant),
        method: given!(matches, xyz, method),
    }
}

/// Whether the option `id` was typed (not its default).
fn typed_here(matches: &ArgMatches, id: &str) -> bool {
    matches.value_source(id) == Some(ValueSource::CommandLine)
}

/// `command` with the look options under their own heading: in every subcommand, and in the
/// viewer's usage without their defaults.
pub fn with_headings(command: clap::Command) -> clap::Command {
    let ids: Vec<clap::Id> = look_options().get_arguments().map(|arg| arg.get_id().clone()).collect();
    let is_look = move |arg: &clap::Arg| ids.contains(arg.get_id());
    let in_subcommand = is_look.clone();
    command
        .mut_subcommands(move |sub| {
            let is_look = in_subcommand.clone();
            sub.mut_args(move |arg| if is_look(&arg) { arg.help_heading(HEADING) } else { arg })
        })
        .mut_args(
            move |arg| if is_look(&arg) { arg.hide_default_value(true).help_heading(VIEWER_HEADING) } else { arg },
        )
}

/// A command holding every look option, for their ids.
fn look_options() -> clap::Command {
    let command = clap::Command::new("look");
    KArgs::augment_args(LookArgs::augment_args(SpectralArgs::augment_args(command)))
}
