//! The compression of the OpenEXR files spectone writes, by the names OpenEXR's tools use
//! (`exrheader`, OpenEXR `ImfCompression.h`): `none`, `rle`, `zips` (ZIP, one scanline per
//! block), `zip` (ZIP, 16 scanlines per block, what OpenEXR tools write by default), `piz`,
//! `pxr24` and `b44`. PXR24 rounds FLOAT samples to 24 bits; B44 compresses HALF channels only,
//! so on spectone's FLOAT channels it stores the samples as they are (OpenEXR
//! `ImfB44Compressor.h`).

use exr::compression::Compression;

use crate::core::choice::named_choice;

/// How a written OpenEXR file is compressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum OutputCompression {
    /// Uncompressed.
    None,
    /// Run-length encoding (lossless).
    Rle,
    /// ZIP (deflate) per scanline (lossless).
    Zips,
    /// ZIP (deflate) per block of 16 scanlines (lossless), OpenEXR's default.
    #[default]
    Zip,
    /// Wavelet + Huffman (lossless).
    Piz,
    /// FLOAT rounded to 24 bits, then ZIP (lossy for FLOAT).
    Pxr24,
    /// 4×4 blocks of HALF in 14 bytes (FLOAT channels are stored uncompressed).
    B44,
}

impl OutputCompression {
    /// Every choice, in the order `--help` lists them.
    pub const ALL: [Self; 7] = [Self::None, Self::Rle, Self::Zips, Self::Zip, Self::Piz, Self::Pxr24, Self::B44];

    /// The command-line name.
    pub fn id(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Rle => "rle",
            Self::Zips => "zips",
            Self::Zip => "zip",
            Self::Piz => "piz",
            Self::Pxr24 => "pxr24",
            Self::B44 => "b44",
        }
    }

    /// The `exr` crate's compression.
    pub fn to_exr(self) -> Compression {
        match self {
            Self::None => Compression::Uncompressed,
            Self::Rle => Compression::RLE,
            Self::Zips => Compression::ZIP1,
            Self::Zip => Compression::ZIP16,
            Self::Piz => Compression::PIZ,
            Self::Pxr24 => Compression::PXR24,
            Self::B44 => Compression::B44,
        }
    }
}

named_choice!(OutputCompression, "compression");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_zip_is_the_default() {
        for c in OutputCompression::ALL {
            assert_eq!(c.id().parse::<OutputCompression>(), Ok(c));
        }
        assert_eq!(OutputCompression::default(), OutputCompression::Zip);
        assert_eq!(
            "zip16".parse::<OutputCompression>().unwrap_err().to_string(),
            "unknown compression `zip16`; expected one of none, rle, zips, zip, piz, pxr24, b44"
        );
    }
}
