//! Showing an image of any size on a GPU whose textures have a largest side (wgpu's
//! `max_texture_dimension_2d`, 8192 on many adapters): the image is cut into square tiles no
//! larger than that, at full resolution and at every halving down to one tile (a level-of-detail
//! pyramid). A view draws only the tiles it sees, at the coarsest level that still gives at
//! least one texel per screen pixel, so texture memory follows the window, not the image.
//!
//! Everything here is plain arithmetic on sizes and rectangles, testable without a window:
//! [`grid`] (levels and tiles), [`placement`] (screen points ↔ image pixels), [`plan`] (which
//! level, which tiles, where each is drawn, which to evict) and [`downsample`] (one halving of
//! RGBA8 pixels in linear light), and [`xyz_pyramid`] (the XYZ image and its halvings, averaged as
//! radiance, that the viewer's shader reads).

pub mod downsample;
pub mod grid;
pub mod placement;
pub mod plan;
pub mod xyz_pyramid;
