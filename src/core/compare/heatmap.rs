//! An error map as a picture: the viridis colour map with a legend bar and its scale below.
//!
//! Viridis (van der Walt & Smith, matplotlib 2.0, 2015) rises monotonically in lightness, so the
//! heat map still reads printed in grey and by colour-blind viewers; the 256 colours are
//! matplotlib's, through the `colorous` crate. Pixels that could not be compared are white, which
//! is lighter than any viridis colour (its top, #fde725, has L* ≈ 91), and named in the legend.

use plotters::prelude::*;
use thiserror::Error;

use crate::core::compare::ErrorMap;
use crate::core::font::register_plot_font;

/// Why the legend could not be drawn.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum HeatMapError {
    /// The top of the scale is not a positive finite number.
    #[error("the heat map's scale must end at a positive finite value, got {0}")]
    BadScale(f64),
    /// The embedded font could not be loaded.
    #[error("drawing the heat map legend: the embedded font")]
    Font,
    /// The drawing backend failed.
    #[error("drawing the heat map legend: {0}")]
    Draw(#[from] LegendError),
}

/// What drawing on the legend's bitmap can fail with (`plotters`' error of its bitmap backend).
pub type LegendError = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;

/// Colour of pixels that were not compared: white.
pub const NOT_COMPARED: [u8; 3] = [255, 255, 255];

/// The legend strip's height in pixels (scaled up with wide images).
const LEGEND_HEIGHT: usize = 72;
/// The narrowest picture: room for the legend's text.
const MIN_WIDTH: usize = 480;
/// Margin left and right of the colour bar.
const MARGIN: usize = 16;

/// The value range the colours span: 0 to `max`; larger values get the top colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeatScale {
    max: f64,
}

impl HeatScale {
    /// Checks that `max` is positive and finite.
    pub fn new(max: f64) -> Result<Self, HeatMapError> {
        if max.is_finite() && max > 0.0 {
            Ok(Self { max })
        } else {
            Err(HeatMapError::BadScale(max))
        }
    }

    /// The top of the scale.
    pub fn max(self) -> f64 {
        self.max
    }

    /// Viridis at `value / max` (clamped to [0, 1]); [`NOT_COMPARED`] for a non-finite value.
    pub fn colour(self, value: f64) -> [u8; 3] {
        if value.is_finite() {
            colorous::VIRIDIS.eval_continuous((value / self.max).clamp(0.0, 1.0)).into_array()
        } else {
            NOT_COMPARED
        }
    }
}

/// A drawn heat map: interleaved 8-bit RGB, the error map at the top left, the legend below.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMapPicture {
    /// Width in pixels (at least the map's).
    pub width: usize,
    /// Height in pixels (the map's plus the legend's).
    pub height: usize,
    /// RGB8, row-major.
    pub rgb8: Vec<u8>,
}

/// Draws `map` with `scale`, and a legend titled `title` that gives the scale's ticks and the
/// count of pixels not compared.
pub fn draw_heat_map(map: &ErrorMap, scale: HeatScale, title: &str) -> Result<HeatMapPicture, HeatMapError> {
    let zoom = (map.width() / 1000).max(1);
    let width = map.width().max(MIN_WIDTH * zoom);
    let height = map.height() + LEGEND_HEIGHT * zoom;
    let mut rgb8 = vec![255u8; width * height * 3];
    for (row, values) in map.values().chunks(map.width()).enumerate() {
        for (col, v) in values.iter().enumerate() {
            let i = (row * width + col) * 3;
            rgb8[i..i + 3].copy_from_slice(&scale.colour(f64::from(*v)));
        }
    }
    let not_compared = map.values().iter().filter(|v| !v.is_finite()).count();
    draw_legend(
        &mut rgb8,
        (width, height),
        map.height(),
        zoom,
        scale,
        &format!("{title}; not compared (white): {not_compared} px"),
    )?;
    Ok(HeatMapPicture { width, height, rgb8 })
}

/// The colour bar from 0 to the scale's top, five ticks with their values, and the title.
fn draw_legend(
    rgb8: &mut [u8],
    (width, height): (usize, usize),
    top: usize,
    zoom: usize,
    scale: HeatScale,
    title: &str,
) -> Result<(), HeatMapError> {
    register_plot_font().map_err(|_| HeatMapError::Font)?;
    let (bar_left, bar_right) = (MARGIN * zoom, width - MARGIN * zoom);
    let (bar_top, bar_height) = (top + 6 * zoom, 14 * zoom);
    for col in bar_left..bar_right {
        let colour = scale.colour(scale.max() * (col - bar_left) as f64 / (bar_right - 1 - bar_left) as f64);
        for row in bar_top..bar_top + bar_height {
            let i = (row * width + col) * 3;
            rgb8[i..i + 3].copy_from_slice(&colour);
        }
    }
    let root = BitMapBackend::with_buffer(rgb8, (width as u32, height as u32)).into_drawing_area();
    let font = ("sans-serif", 13 * zoom as u32).into_font();
    let style = TextStyle::from(font).color(&BLACK);
    for tick in 0..=4 {
        let x = bar_left + (bar_right - 1 - bar_left) * tick / 4;
        let label = tick_label(scale.max() * tick as f64 / 4.0);
        let tick_top = (bar_top + bar_height) as i32;
        root.draw(&PathElement::new(vec![(x as i32, tick_top), (x as i32, tick_top + 3 * zoom as i32)], BLACK))?;
        let (w, _) = root.estimate_text_size(&label, &style)?;
        let left = (x as i32 - w as i32 / 2).clamp(0, (width - w as usize) as i32);
        root.draw_text(&label, &style, (left, tick_top + 9 * zoom as i32))?;
    }
    root.draw_text(title, &style, (bar_left as i32, (bar_top + bar_height + 30 * zoom) as i32))?;
    Ok(root.present()?)
}

/// A tick value with four significant digits, in plain or scientific notation by size.
fn tick_label(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&v.abs()) {
        let decimals = (3 - v.abs().log10().floor() as i32).max(0) as usize;
        let text = format!("{v:.decimals$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    } else {
        format!("{v:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_matplotlib_viridis() {
        // matplotlib's _viridis_data (matplotlib/_cm_listed.py): first #440154, last #fde725,
        // entry 128 #21918c.
        let scale = HeatScale::new(2.0).unwrap();
        assert_eq!(scale.colour(0.0), [0x44, 0x01, 0x54]);
        assert_eq!(scale.colour(2.0), [0xfd, 0xe7, 0x25]);
        assert_eq!(scale.colour(50.0), [0xfd, 0xe7, 0x25]);
        assert_eq!(scale.colour(-1.0), [0x44, 0x01, 0x54]);
        assert_eq!(scale.colour(f64::NAN), NOT_COMPARED);
        // colorous smooths the 256 entries with a B-spline: within a code of the table between.
        let mid = HeatScale::new(1.0).unwrap().colour(128.0 / 255.0);
        for (got, want) in mid.iter().zip([0x21u8, 0x91, 0x8c]) {
            assert!(got.abs_diff(want) <= 1, "{mid:?}");
        }
    }

    #[test]
    fn lightness_rises_so_the_map_reads_in_grey() {
        // Rec.709 luma of the 8-bit codes rises along the map.
        let scale = HeatScale::new(1.0).unwrap();
        let luma = |c: [u8; 3]| 0.2126 * f64::from(c[0]) + 0.7152 * f64::from(c[1]) + 0.0722 * f64::from(c[2]);
        let lumas: Vec<f64> = (0..=20).map(|i| luma(scale.colour(f64::from(i) / 20.0))).collect();
        assert!(lumas.windows(2).all(|w| w[1] > w[0]), "{lumas:?}");
        assert!(luma(NOT_COMPARED) > lumas[20]);
    }

    #[test]
    fn picture_keeps_the_map_at_the_top_left_and_adds_a_legend() {
        let map = ErrorMap::new(2, 1, vec![0.0, f32::NAN]).unwrap();
        let picture = draw_heat_map(&map, HeatScale::new(1.0).unwrap(), "ΔE2000").unwrap();
        assert_eq!((picture.width, picture.height), (MIN_WIDTH, 1 + LEGEND_HEIGHT));
        assert_eq!(&picture.rgb8[..6], &[0x44, 0x01, 0x54, 255, 255, 255]);
        // The bar's right end is the top colour; some text pixels are dark.
        let row = 1 + 6 + 7;
        let i = (row * picture.width + picture.width - MARGIN - 1) * 3;
        assert_eq!(&picture.rgb8[i..i + 3], &[0xfd, 0xe7, 0x25]);
        let below_bar = &picture.rgb8[(row + 10) * picture.width * 3..];
        assert!(below_bar.chunks(3).any(|c| c.iter().all(|v| *v < 100)), "tick labels drawn");
    }

    #[test]
    fn scale_must_be_positive() {
        assert!(HeatScale::new(0.0).is_err());
        assert_eq!(
            HeatScale::new(f64::NAN).unwrap_err().to_string(),
            "the heat map's scale must end at a positive finite value, got NaN"
        );
    }

    #[test]
    fn ticks_read_well() {
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(2.5), "2.5");
        assert_eq!(tick_label(12.0), "12");
        assert_eq!(tick_label(0.0125), "0.0125");
        assert_eq!(tick_label(1234.0), "1234");
        assert_eq!(tick_label(2.0e-5), "2.000e-5");
    }
}
