//! `spectone spectrum FILE --at X,Y | --region X0,Y0,X1,Y1`: the stored spectrum of a pixel, or
//! the mean and σ of a rectangle, as CSV with the bands' edges and centres and the unit.

use std::io::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{bail, Context, Result};
use clap::Args;

use super::info::FileArgs;
use crate::core::colour::exposure::Exposure;
use crate::core::formats::envi::read_envi;
use crate::core::formats::exr::read_exr;
use crate::core::formats::registry::{format_of, Reader};
use crate::core::formats::spectrum_csv::{spectra_csv, SpectrumColumn};
use crate::core::input::Input;
use crate::core::pipeline::Pipeline;
use crate::core::render::export::{write_atomically, EncodeError};
use crate::core::source::{Opened, Source};
use crate::core::spectral::image::{Quantity, SpectralImage};
use crate::core::spectral::region::{region_spectrum, Region, RegionSpectrum};

/// The first and last pixel of a region, (column, row) each.
type Corners = ((usize, usize), (usize, usize));

/// Arguments of `spectone spectrum`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  spectone spectrum cornell_box_31.exr --at 120,200              one pixel's bands to stdout
  spectone spectrum cornell_box_31.exr --region 10,10,40,30 -o wall.csv")]
pub struct SpectrumArgs {
    /// Spectral image (.exr or .npy).
    file: PathBuf,
    /// The pixel: column, row (0, 0 is the top left).
    #[arg(long, value_name = "X,Y", value_parser = parse_point, conflicts_with = "region", required_unless_present = "region")]
    at: Option<(usize, usize)>,
    /// A rectangle, corners included: X0,Y0,X1,Y1 (columns X0–X1, rows Y0–Y1).
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_region)]
    region: Option<Corners>,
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
    let csv = csv(image, &spectrum, &format!("{} {what}", args.file.display()), &unit, args.at.is_some())?;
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
/// default), ENVI's radiance as converted on reading, "reflectance (unitless)", or, for formats
/// that record none (`.npy`, TIFF, band folders), the values as stored.
fn open_with_unit(input: &Input) -> Result<(Arc<Source>, String)> {
    let mut pipeline = Pipeline::new();
    let Input::File { path, options } = input else { bail!("the seed scene has no stored bands") };
    // The header (for the unit) and the image come from one read, adopted by the pipeline.
    let (opened, unit) = match format_of(path).map(|f| f.reader) {
        Some(Reader::Exr) => {
            let image = read_exr(path, &options.exr)?;
            let units = image.info.emissive_units.clone();
            (Opened::from_exr(path, image)?, units)
        }
        Some(Reader::Envi) => {
            let envi = read_envi(path, &options.envi())?;
            let unit = format!("W·m⁻²·sr⁻¹·nm⁻¹ (read from the ENVI file: {})", envi.report.scaling);
            (Opened { source: Source::Spectral(envi.image), exposure: Exposure::NONE }, Some(unit))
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
        (Source::Spectral(s), _) if s.quantity() == Quantity::Reflectance => "reflectance (unitless)".to_string(),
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
