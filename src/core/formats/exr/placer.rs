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
        let (dw, dh) = self.display.size;
        // Data-window pixel (x, y) sits at display pixel (pos.x - display.min.x + x, …).
        let dx0 = i64::from(pos.x()) - i64::from(self.display.min.0);
        let dy0 = i64::from(pos.y()) - i64::from(self.display.min.1);
        let sample = |i: usize| -> f32 {
            match &channel.sample_data {
                FlatSamples::F16(v) => v[i].to_f32(),
                FlatSamples::F32(v) => v[i],
                FlatSamples::U32(v) => v[i] as f32,
            }
        };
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
        Ok(())
    }
}
