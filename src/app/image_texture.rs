//! The image texture, written from two threads: by the conversion worker for every update of an
//! image already on screen (a slider move reaches the texture without waiting for the UI thread
//! to finish painting its current frame), and by the UI thread for the first frame of a new
//! image, together with fitting the view to it. Each write carries its job id and an older frame
//! never replaces a newer one, so whoever writes last, the texture holds the newest frame.

use std::sync::{Arc, Mutex, PoisonError};

use egui::{ColorImage, TextureHandle};

use super::viewer::IMAGE_SAMPLING;

/// The texture and the id of the job whose pixels it holds.
pub struct ImageTexture {
    /// For drawing: a handle reads the current size and id from egui's texture manager.
    handle: TextureHandle,
    /// For writing: `TextureHandle::set` needs `&mut`, and the id check must be atomic with it.
    writer: Mutex<(TextureHandle, u64)>,
}

impl ImageTexture {
    /// A 1×1 black texture that no job has written yet.
    pub fn new(ctx: &egui::Context) -> Arc<Self> {
        let handle = ctx.load_texture("image", ColorImage::filled([1, 1], egui::Color32::BLACK), IMAGE_SAMPLING);
        Arc::new(Self { writer: Mutex::new((handle.clone(), 0)), handle })
    }

    /// The handle to draw with.
    pub fn handle(&self) -> &TextureHandle {
        &self.handle
    }

    /// Sets the pixels of job `id` unless a newer job's are already there; says whether it did.
    pub fn set_if_newer(&self, id: u64, image: &Arc<ColorImage>) -> bool {
        let mut writer = self.writer.lock().unwrap_or_else(PoisonError::into_inner);
        if id <= writer.1 {
            return false;
        }
        writer.0.set(Arc::clone(image), IMAGE_SAMPLING);
        writer.1 = id;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_older_frame_never_replaces_a_newer_one() {
        let ctx = egui::Context::default();
        let texture = ImageTexture::new(&ctx);
        let image = |w: usize| Arc::new(ColorImage::filled([w, 1], egui::Color32::WHITE));
        assert!(texture.set_if_newer(2, &image(2)));
        assert_eq!(texture.handle().size(), [2, 1]);
        assert!(!texture.set_if_newer(1, &image(1)), "job 1 arrives late");
        assert!(!texture.set_if_newer(2, &image(3)), "the same job twice");
        assert_eq!(texture.handle().size(), [2, 1]);
        assert!(texture.set_if_newer(3, &image(4)));
        assert_eq!(texture.handle().size(), [4, 1]);
    }
}
