//! `spectone spectrum FILE --at X,Y | --region X0,Y0,X1,Y1`: the stored spectrum of a pixel, or
//! the mean and σ of a rectangle, as CSV with the bands' edges and centres and the unit; with
//! `--pair X,Y` (or `--pair-region`) also a second spectrum and, for a reflectance cube, the
//! pair's metamerism under `--lights` (ΔE2000 and the CIE special metamerism index).

use std::io::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{bail, Context, Result};
use clap::Args;

use super::band_formats;
use super::info::FileArgs;
use crate::core::compare::metamerism::{default_lights, pair_metamerism};
use crate::core::formats::exr::read_exr;
use crate::core::formats::registry::{format_of, Reader};
use crate::core::formats::spectrum_csv::{spectra_csv, SpectrumColumn};
use crate::core::input::Input;
use crate::core::pipeline::Pipeline;
use crate::core::render::export::{write_atomically, EncodeError};
use crate::core::source::{Opened, Source};
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::illuminant::Illuminant;
use crate::core::spectral::image::{Quantity, SpectralImage};
use crate::core::spectral::method::IntegrationMethod;
use crate::core::spectral::region::{region_spectrum, Region, RegionSpectrum};

/// The first and last pixel of a region, (column, row) each.
type Corners = ((usize, usize), (usize, usize));

/// Arguments of `spectone spectrum`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  spectone spectrum cornell_box_31.exr --at 120,200              one pixel's bands to stdout
  spectone spectrum cornell_box_31.exr --region 10,10,40,30 -o wall.csv
  spectone spectrum paints.npy --at 3,4 --pair 40,4 --lights d65,a      metamerism of two pixels")]
pub struct SpectrumArgs {
    /// Spectral image (any spectral format spectone reads: see `--help`).
    #[arg(long_help = super::input_help("Spectral image", ""))]
    file: PathBuf,
    /// The pixel: column, row (0, 0 is the top left).
    #[arg(long, value_name = "X,Y", value_parser = parse_point, conflicts_with = "region", required_unless_present = "region")]
    at: Option<(usize, usize)>,
    /// A rectangle, corners included: X0,Y0,X1,Y1 (columns X0–X1, rows Y0–Y1).
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_region)]
    region: Option<Corners>,
    /// A second pixel, X,Y: its spectrum is a second column, and for a reflectance cube the
    /// pair's ΔE2000 under each of --lights and the special metamerism index follow as comments.
    #[arg(long, value_name = "X,Y", value_parser = parse_point, conflicts_with = "pair_region")]
    pair: Option<(usize, usize)>,
    /// A second region, X0,Y0,X1,Y1 (its mean spectrum), as --pair.
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_region)]
    pair_region: Option<Corners>,
    /// The lights a pair is compared under, the first being the reference of the metamerism
    /// index (default: d65,a,f11).
    #[arg(long, value_delimiter = ',', value_name = "LIGHT,…")]
    lights: Vec<Illuminant>,
    /// Colour-matching functions for the pair's colours: 1931, 1964 or 2015.
    #[arg(long, default_value_t = Observer::Cie1931)]
    observer: Observer,
    #[command(flatten)]
    open: FileArgs,
    /// Write the CSV here instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

/// Runs `spectone spectrum`.
pub fn run(args: &SpectrumArgs) -> Result<()> {
    let input = Input::File { path: args.file.clone(), options: args.open.open_options() };
    let (source, unit) = open_with_unit(&input)?;
    let image = cube(&source).with_context(|| format!("{}", args.file.display()))?;
    let size = (image.width(), image.height());
    let (region, what) = match (args.at, args.region) {
        (Some(point), _) => (Region::pixel(point, size)?, format!("pixel ({}, {})", point.0, point.1)),
        (None, Some((start, end))) => {
            (Region::new(start, end, size)?, format!("region ({}, {})–({}, {})", start.0, start.1, end.0, end.1))
        }
        (None, None) => bail!("give --at X,Y or --region X0,Y0,X1,Y1"),
    };
    let spectrum = region_spectrum(image, &region);
    let what = format!("{} {what}", args.file.display());
    let csv = match pair(args, size)? {
        None => csv(image, &spectrum, &what, &unit, args.at.is_some())?,
        Some((second, second_what)) => {
            let second = region_spectrum(image, &second);
            let mut comments =
                vec![format!("spectone spectrum of {what} and of {second_what}"), format!("unit: {unit}")];
            if image.quantity() == Quantity::Reflectance {
                comments.extend(metamerism_lines(args, image, [&spectrum.mean, &second.mean], &second_what)?);
            } else {
                comments.push("no metamerism: the image is radiance, so its light is its own".to_string());
            }
            let columns = [SpectrumColumn::new("first", spectrum.mean)?, SpectrumColumn::new("second", second.mean)?];
            spectra_csv(image.bins(), &comments, &columns)?
        }
    };
    match &args.output {
        Some(path) => {
            write_atomically(path, args.force, |f| f.write_all(csv.as_bytes()).map_err(EncodeError::from))?;
            println!("wrote {} ({} bands, {} pixels)", path.display(), image.bins().len(), spectrum.pixels);
        }
        None => print!("{csv}"),
    }
    Ok(())
}

/// The opened image and the unit of its band values: an EXR's `emissiveUnits` (or the layout's
/// default), the band formats' as reading made it (ENVI's, EnMAP's and the HDF5 products'
/// radiance converted, TIFF's and band folders' as stored), "reflectance (unitless)", or, for
/// `.npy`, the values as stored.
fn open_with_unit(input: &Input) -> Result<(Arc<Source>, String)> {
    let mut pipeline = Pipeline::new();
    let Input::File { path, options } = input else { bail!("the seed scene has no stored bands") };
    // The header (for the unit) and the image come from one read, adopted by the pipeline.
    let (opened, unit) = match format_of(path).map(|f| f.reader) {
        Some(Reader::Exr) => {
            let image = read_exr(path, &options.exr())?;
            let units = image.info.emissive_units.clone();
            (Opened::from_exr(path, image)?, units)
        }
        _ if band_formats::describes(path) => {
            let read = band_formats::read(path, options)?;
            let unit = read.unit();
            (read.opened, Some(unit))
        }
        _ => {
            let source = pipeline.source(input)?.0;
            return Ok((Arc::clone(&source), unit_of(&source, Some("as stored (the file records no unit)".into()))));
        }
    };
    pipeline.adopt(input.clone(), opened);
    let source = pipeline.source(input)?.0;
    let unit = unit_of(&source, unit);
    Ok((source, unit))
}

/// "reflectance (unitless)" for a reflectance cube, else the file's unit.
fn unit_of(source: &Source, file_unit: Option<String>) -> String {
    match (source, file_unit) {
        (Source::Spectral(s), _) if s.quantity() == Quantity::Reflectance => Quantity::Reflectance.unit().to_string(),
        (_, Some(u)) => u,
        (_, None) => "not given in the file".to_string(),
    }
}

/// The cube a spectrum is read from, or why there is none.
fn cube(source: &Source) -> Result<&SpectralImage> {
    match source {
        Source::Spectral(image) => Ok(image),
        Source::Bispectral(image) => Ok(image.diagonal()),
        Source::Colour(_) => bail!("a colour image (RGB or XYZ) has no spectral bands"),
        Source::Seed(_) => bail!("the seed scene has no stored bands"),
        Source::Streamed(cube) => Err(cube.needs_whole_cube("reading spectra").into()),
    }
}

/// The second region of a pair, and its description, when `--pair` or `--pair-region` is given.
fn pair(args: &SpectrumArgs, size: (usize, usize)) -> Result<Option<(Region, String)>> {
    Ok(match (args.pair, args.pair_region) {
        (Some(p), _) => Some((Region::pixel(p, size)?, format!("pixel ({}, {})", p.0, p.1))),
        (None, Some((a, b))) => {
            Some((Region::new(a, b, size)?, format!("region ({}, {})–({}, {})", a.0, a.1, b.0, b.1)))
        }
        (None, None) => None,
    })
}

/// The comment lines of a pair's metamerism: one per light, its ΔE2000 and special index.
fn metamerism_lines(
    args: &SpectrumArgs,
    image: &SpectralImage,
    pair: [&[f64]; 2],
    second: &str,
) -> Result<Vec<String>> {
    let lights = if args.lights.is_empty() { default_lights() } else { args.lights.clone() };
    let rows = pair_metamerism(image.bins(), pair, args.observer.cmf(), IntegrationMethod::Exact, &lights)?;
    let mut lines = vec![format!(
        "metamerism against {second} ({}, exact bin weights): ΔE2000 in CIELAB of each light's white; \
         special metamerism index (CIE 015:2018 §9.2.2) for the change from {}",
        args.observer.label(),
        lights[0]
    )];
    for row in &rows {
        lines.push(format!("{}: ΔE2000 {:.4}, index {:.4}", row.illuminant, row.delta_e, row.index));
    }
    Ok(lines)
}

/// `#` comment lines (what, unit, pixel count), then one row per band: index, edges, centre, and
/// the value (one pixel) or the mean and σ (a region), in the layout of [`spectra_csv`].
fn csv(image: &SpectralImage, s: &RegionSpectrum, what: &str, unit: &str, one_pixel: bool) -> Result<String> {
    let comments = [
        format!("spectone spectrum of {what}"),
        format!("unit: {unit}"),
        format!("pixels: {} ({} left out for NaN or infinite bands)", s.pixels, s.nonfinite),
    ];
    let columns = if one_pixel {
        vec![SpectrumColumn::new("value", s.mean.clone())?]
    } else {
        vec![SpectrumColumn::new("mean", s.mean.clone())?, SpectrumColumn::new("sigma", s.sigma.clone())?]
    };
    Ok(spectra_csv(image.bins(), &comments, &columns)?)
}

/// `X,Y`.
fn parse_point(s: &str) -> Result<(usize, usize), String> {
    match numbers(s).as_deref() {
        Some([x, y]) => Ok((*x, *y)),
        _ => Err(format!("`{s}` is not a pixel like 120,200 (column, row)")),
    }
}

/// `X0,Y0,X1,Y1`.
fn parse_region(s: &str) -> Result<Corners, String> {
    match numbers(s).as_deref() {
        Some([x0, y0, x1, y1]) => Ok(((*x0, *y0), (*x1, *y1))),
        _ => Err(format!("`{s}` is not a region like 10,10,40,30 (X0,Y0,X1,Y1)")),
    }
}

fn numbers(s: &str) -> Option<Vec<usize>> {
    s.split(',').map(|v| v.trim().parse().ok()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_and_regions_parse() {
        assert_eq!(parse_point("3, 4"), Ok((3, 4)));
        assert_eq!(parse_point("3"), Err("`3` is not a pixel like 120,200 (column, row)".into()));
        assert_eq!(parse_region("1,2,3,4"), Ok(((1, 2), (3, 4))));
        assert!(parse_region("1,2,3,-4").is_err());
    }
}
