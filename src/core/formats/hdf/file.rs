//! One HDF5 file opened through the HDF5 C library (`hdf5-metno`): its datasets and attributes
//! by path, each read into Rust values and every library error wrapped in an [`HdfError`] that
//! names the file and the object. NetCDF4 files are HDF5 files: a NetCDF variable is a dataset,
//! a NetCDF group a group, and a NetCDF attribute an HDF5 attribute.

use std::ops::Range;
use std::path::{Path, PathBuf};

use hdf5_metno::types::{FixedAscii, FixedUnicode, TypeDescriptor, VarLenAscii, VarLenUnicode};
use hdf5_metno::{Attribute, Dataset, Hyperslab, Location, Selection, SliceOrIndex};

use super::HdfError;

/// The longest fixed-length text attribute read (longer ones are cut by the library).
const TEXT_BYTES: usize = 4096;

/// An open HDF5 file and its path, for messages.
pub struct H5 {
    path: PathBuf,
    file: hdf5_metno::File,
}

impl H5 {
    /// Opens `path` read-only; a file that is not HDF5 (or is truncated) is refused here.
    pub fn open(path: &Path) -> Result<Self, HdfError> {
        let file = hdf5_metno::File::open(path)
            .map_err(|source| HdfError::Open { path: path.to_path_buf(), reason: source.to_string() })?;
        Ok(Self { path: path.to_path_buf(), file })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether an object (group or dataset) exists at `name` (`a/b/c`).
    pub fn has(&self, name: &str) -> bool {
        // H5Lexists fails on a missing intermediate group, so each level is asked in turn.
        let mut prefix = String::new();
        name.split('/').all(|part| {
            if !prefix.is_empty() {
                prefix.push('/');
            }
            prefix.push_str(part);
            self.file.link_exists(&prefix)
        })
    }

    /// The dataset at `name`.
    pub fn dataset(&self, name: &str) -> Result<Dataset, HdfError> {
        if !self.has(name) {
            return Err(HdfError::Missing { path: self.path.clone(), object: format!("dataset `{name}`") });
        }
        self.file.dataset(name).map_err(|e| self.read_error(name, &e))
    }

    /// The shape of the dataset at `name`, which must have `rank` dimensions.
    pub fn shape(&self, name: &str, rank: usize, meaning: &'static str) -> Result<Vec<usize>, HdfError> {
        let shape = self.dataset(name)?.shape();
        if shape.len() != rank {
            return Err(HdfError::Rank {
                path: self.path.clone(),
                dataset: name.to_string(),
                shape,
                expected: meaning,
            });
        }
        Ok(shape)
    }

    /// The stored type of the dataset at `name`, as the library names it (`uint16`, `float32`, …).
    pub fn type_name(&self, name: &str) -> Result<String, HdfError> {
        let dataset = self.dataset(name)?;
        let descriptor = dataset.dtype().and_then(|t| t.to_descriptor()).map_err(|e| self.read_error(name, &e))?;
        Ok(descriptor.to_string())
    }

    /// The names at the file's root, for a message.
    pub fn root_members(&self) -> String {
        match self.file.member_names() {
            Ok(names) if !names.is_empty() => names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", "),
            _ => "nothing".to_string(),
        }
    }

    /// A one-dimensional numeric dataset as f64, every value finite.
    pub fn vector(&self, name: &str) -> Result<Vec<f64>, HdfError> {
        self.shape(name, 1, "one value per band")?;
        let values: Vec<f64> = self.dataset(name)?.read_raw().map_err(|e| self.read_error(name, &e))?;
        self.finite(&format!("dataset `{name}`"), values)
    }

    /// A two-dimensional integer dataset (rows × columns) as i64, and its shape.
    pub fn table(&self, name: &str, meaning: &'static str) -> Result<(Vec<i64>, (usize, usize)), HdfError> {
        let shape = self.shape(name, 2, meaning)?;
        let values = self.dataset(name)?.read_raw().map_err(|e| self.read_error(name, &e))?;
        Ok((values, (shape[0], shape[1])))
    }

    /// The samples of rows `rows` and columns `cols` (all bands) of the 3-D dataset `name` whose
    /// row and column axes are `axes`, as f32 in the dataset's axis order (the library converts integers and
    /// doubles): one hyperslab, so only the chunks it touches are read.
    pub fn block(
        &self,
        name: &str,
        axes: [usize; 2],
        rows: Range<usize>,
        cols: Range<usize>,
    ) -> Result<Vec<f32>, HdfError> {
        let mut slices = vec![SliceOrIndex::from(..); 3];
        slices[axes[0]] = SliceOrIndex::from(rows);
        slices[axes[1]] = SliceOrIndex::from(cols);
        let selection = Selection::new(Hyperslab::from(slices));
        let block = self
            .dataset(name)?
            .read_slice::<f32, _, ndarray::IxDyn>(selection)
            .map_err(|e| self.read_error(name, &e))?;
        Ok(block.into_raw_vec_and_offset().0)
    }

    /// The chunk shape of the dataset at `name`, if it is chunked (for reading whole chunks).
    pub fn chunk(&self, name: &str) -> Result<Option<Vec<usize>>, HdfError> {
        Ok(self.dataset(name)?.chunk())
    }

    /// The numeric attribute `attribute` of the object at `object` ("" for the root): all its
    /// values, every one finite; `None` when absent.
    pub fn numbers(&self, object: &str, attribute: &str) -> Result<Option<Vec<f64>>, HdfError> {
        let Some(attr) = self.attribute(object, attribute)? else { return Ok(None) };
        let what = attribute_name(object, attribute);
        let values: Vec<f64> = attr.read_raw().map_err(|e| self.read_error(&what, &e))?;
        self.finite(&format!("attribute `{what}`"), values).map(Some)
    }

    /// The numeric attribute `attribute` of `object`, which must hold one value.
    pub fn number(&self, object: &str, attribute: &str) -> Result<Option<f64>, HdfError> {
        let Some(values) = self.numbers(object, attribute)? else { return Ok(None) };
        match values[..] {
            [v] => Ok(Some(v)),
            _ => Err(HdfError::Value {
                path: self.path.clone(),
                object: format!("attribute `{}`", attribute_name(object, attribute)),
                text: format!("{} values", values.len()),
                reason: "is not one number",
            }),
        }
    }

    /// The text attribute `attribute` of `object` (fixed or variable length, ASCII or UTF-8),
    /// trimmed; `None` when absent.
    pub fn text(&self, object: &str, attribute: &str) -> Result<Option<String>, HdfError> {
        let Some(attr) = self.attribute(object, attribute)? else { return Ok(None) };
        let what = attribute_name(object, attribute);
        let error = |e: hdf5_metno::Error| self.read_error(&what, &e);
        let text = match attr.dtype().and_then(|t| t.to_descriptor()).map_err(error)? {
            TypeDescriptor::VarLenUnicode => attr.read_scalar::<VarLenUnicode>().map_err(error)?.as_str().to_string(),
            TypeDescriptor::VarLenAscii => attr.read_scalar::<VarLenAscii>().map_err(error)?.as_str().to_string(),
            TypeDescriptor::FixedAscii(_) => {
                attr.read_scalar::<FixedAscii<TEXT_BYTES>>().map_err(error)?.as_str().to_string()
            }
            TypeDescriptor::FixedUnicode(_) => {
                attr.read_scalar::<FixedUnicode<TEXT_BYTES>>().map_err(error)?.as_str().to_string()
            }
            other => {
                return Err(HdfError::Value {
                    path: self.path.clone(),
                    object: format!("attribute `{what}`"),
                    text: format!("{other}"),
                    reason: "is not text",
                })
            }
        };
        Ok(Some(text.trim().to_string()))
    }

    fn attribute(&self, object: &str, attribute: &str) -> Result<Option<Attribute>, HdfError> {
        let find = |location: &Location| -> hdf5_metno::Result<Option<Attribute>> {
            if location.attr_names()?.iter().any(|n| n == attribute) {
                location.attr(attribute).map(Some)
            } else {
                Ok(None)
            }
        };
        let found = if object.is_empty() {
            find(&self.file)
        } else if !self.has(object) {
            return Err(HdfError::Missing { path: self.path.clone(), object: format!("object `{object}`") });
        } else if let Ok(dataset) = self.file.dataset(object) {
            find(&dataset)
        } else {
            self.file.group(object).and_then(|group| find(&group))
        };
        found.map_err(|e| self.read_error(&attribute_name(object, attribute), &e))
    }

    fn finite(&self, object: &str, values: Vec<f64>) -> Result<Vec<f64>, HdfError> {
        match values.iter().position(|v| !v.is_finite()) {
            None => Ok(values),
            Some(i) => Err(HdfError::Value {
                path: self.path.clone(),
                object: object.to_string(),
                text: format!("value {} = {}", i + 1, values[i]),
                reason: "is not a finite number",
            }),
        }
    }

    /// The library's error reading `object`, with the file and the object named.
    pub fn read_error(&self, object: &str, e: &hdf5_metno::Error) -> HdfError {
        HdfError::Read { path: self.path.clone(), object: object.to_string(), reason: e.to_string() }
    }
}

/// `object@attribute`, or `@attribute` for the root's, as messages name an attribute.
fn attribute_name(object: &str, attribute: &str) -> String {
    format!("{object}@{attribute}")
}
