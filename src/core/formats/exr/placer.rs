//! Copying decoded channels into display-window cubes: the OpenEXR data window may be smaller
//! than, larger than, or offset from the display window, and the image is the display window.

use std::path::Path;

use exr::meta::header::Header;
use exr::prelude::FlatSamples;

use super::error::{ExrError, InvalidContent};
use super::info::Window;
use super::ChannelRef;

/// Copies decoded channels into display-window cubes.
pub(super) struct Placer<'a> {
    image: &'a DecodedImage,
    headers: &'a [Header],
    pub(super) display: Window,
}

/// What the `exr` crate decodes: every part, every channel, flat samples.
pub(super) type DecodedImage = exr::image::Image<exr::image::Layers<exr::image::AnyChannels<FlatSamples>>>;

impl<'a> Placer<'a> {
    pub(super) fn new(image: &'a DecodedImage, headers: &'a [Header], display: Window) -> Self {
        Self { image, headers, display }
    }

    /// Writes the channel at `band` into `out[pixel·stride + offset]` (display window).
    pub(super) fn place(
        &self,
        path: &Path,
        band: &ChannelRef,
        out: &mut [f32],
        stride: usize,
        offset: usize,
    ) -> Result<(), ExrError> {
        let missing = || ExrError::Invalid {
            path: path.to_path_buf(),
            reason: InvalidContent::NoPixelData { part: band.part, channel: band.channel },
        };
        let layer = self.image.layer_data.get(band.part).ok_or_else(missing)?;
        // The decoded channel list is the header's list (both sorted by name), so indices agree.
        let channel = layer.channel_data.list.get(band.channel).ok_or_else(missing)?;
        let name = channel.name.to_string();
        let declared =
            self.headers.get(band.part).and_then(|h| h.channels.list.get(band.channel)).map(|c| c.name.to_string());
        if declared.as_deref() != Some(name.as_str()) {
            return Err(missing());
        }
        let (lw, lh) = (layer.size.x(), layer.size.y());
        let pos = layer.attributes.layer_position;
        let expected = lw * lh;
        if channel.sample_data.len() != expected {
            let found = channel.sample_data.len();
            return Err(ExrError::Invalid {
                path: path.to_path_buf(),
                reason: InvalidContent::SampleCount { channel: name, found, width: lw, height: lh },
            });
        }
        let sample = |i: usize| -> f32 {
            match &channel.sample_data {
                FlatSamples::F16(v) => v[i].to_f32(),
                FlatSamples::F32(v) => v[i],
                FlatSamples::U32(v) => v[i] as f32,
            }
        };
        copy_into_display(
            self.display,
            (i64::from(pos.x()), i64::from(pos.y())),
            (lw, lh),
            sample,
            out,
            stride,
            offset,
        );
        Ok(())
    }
}

/// A channel's samples over its part's data window: `cols × rows` samples, row-major, the first
/// at pixel `origin`, one every `step` pixels.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Plane {
    pub(super) origin: (i64, i64),
    pub(super) step: (usize, usize),
    pub(super) cols: usize,
    pub(super) rows: usize,
    pub(super) data: Vec<f32>,
}

impl Placer<'_> {
    /// The full-resolution channel at `band` as a plane over its data window.
    pub(super) fn plane(&self, path: &Path, band: &ChannelRef) -> Result<Plane, ExrError> {
        let layer = self.image.layer_data.get(band.part);
        let (lw, lh, pos) = layer.map_or((0, 0, (0, 0)), |l| {
            let p = l.attributes.layer_position;
            (l.size.x(), l.size.y(), (i64::from(p.x()), i64::from(p.y())))
        });
        // Placed into a window that is the data window itself, the channel is copied as is.
        let window = Window { min: (pos.0 as i32, pos.1 as i32), size: (lw, lh) };
        let mut data = vec![0.0f32; lw * lh];
        Placer { image: self.image, headers: self.headers, display: window }.place(path, band, &mut data, 1, 0)?;
        Ok(Plane { origin: pos, step: (1, 1), cols: lw, rows: lh, data })
    }
}

/// Writes `size` data-window samples (`sample(i)`, row-major, the first at pixel `pos`) into
/// `out[pixel·stride + offset]` of the `display` window; what falls outside is dropped.
pub(super) fn copy_into_display(
    display: Window,
    pos: (i64, i64),
    (lw, lh): (usize, usize),
    sample: impl Fn(usize) -> f32,
    out: &mut [f32],
    stride: usize,
    offset: usize,
) {
    let (dw, dh) = display.size;
    // Data-window pixel (x, y) sits at display pixel (pos.x - display.min.x + x, …).
    let dx0 = pos.0 - i64::from(display.min.0);
    let dy0 = pos.1 - i64::from(display.min.1);
    for y in 0..lh {
        let row = dy0 + y as i64;
        if row < 0 || row >= dh as i64 {
            continue;
        }
        // Columns of this data row that fall inside the display window.
        let x_start = (-dx0).max(0) as usize;
        let x_end = ((dw as i64 - dx0).min(lw as i64)).max(0) as usize;
        for x in x_start..x_end {
            let col = (dx0 + x as i64) as usize;
            out[(row as usize * dw + col) * stride + offset] = sample(y * lw + x);
        }
    }
}
