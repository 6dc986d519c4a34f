//! Machado, Oliveira & Fernandes (2009)'s anomalous-trichromacy matrices, which act on linear
//! sRGB: the matrix path for colour images, which have no spectra to shift a cone under.

use std::sync::OnceLock;

use super::colorspace::Mat3;
use super::dichromacy::Deficiency;
use crate::core::spectral::tabulated::parse_table;

/// The tabulated matrices: `[deficiency][severity·10]`, severities 0, 0.1, …, 1.
type Table = [[Mat3; 11]; 3];

fn table() -> &'static Table {
    static TABLE: OnceLock<Table> = OnceLock::new();
    TABLE.get_or_init(|| {
        // Compiled in and checked by `embedded_table_has_its_published_values`: a failure here is
        // a build defect, not user input.
        let text = include_str!("../../../data/machado_2009_cvd.csv");
        let table = parse_table("machado_2009_cvd.csv", text).expect("embedded Machado table is valid");
        assert_eq!(table.lambda().len(), 11, "machado_2009_cvd.csv has 11 severities");
        let mut out = [[[[0.0; 3]; 3]; 11]; 3];
        for (d, matrices) in out.iter_mut().enumerate() {
            for (s, m) in matrices.iter_mut().enumerate() {
                for (i, cell) in m.iter_mut().flatten().enumerate() {
                    *cell = table.columns()[9 * d + i][s];
                }
            }
        }
        out
    })
}

/// Machado et al. (2009)'s linear-sRGB matrix for `deficiency` at `severity` (0–1, clamped),
/// linear between the tabulated severities, as colour-science's `matrix_cvd_Machado2009` does.
///
/// ```
/// # use spectone::core::colour::machado::machado_rgb_matrix;
/// # use spectone::core::colour::dichromacy::Deficiency;
/// // Halfway between the 0.5 and 0.6 protanomaly matrices: (0.458064 + 0.38545) / 2.
/// assert!((machado_rgb_matrix(Deficiency::Protan, 0.55)[0][0] - 0.4218_f64).abs() < 1e-4);
/// ```
pub fn machado_rgb_matrix(deficiency: Deficiency, severity: f64) -> Mat3 {
    let matrices = &table()[deficiency.cone().index()];
    let position = severity.clamp(0.0, 1.0) * 10.0;
    let low = (position.floor() as usize).min(9);
    let t = position - low as f64;
    let (a, b) = (&matrices[low], &matrices[low + 1]);
    std::array::from_fn(|r| std::array::from_fn(|c| a[r][c] + t * (b[r][c] - a[r][c])))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_table_has_its_published_values() {
        assert_eq!(machado_rgb_matrix(Deficiency::Protan, 0.0), [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(machado_rgb_matrix(Deficiency::Protan, 1.0)[0], [0.152286, 1.052583, -0.204868]);
        assert_eq!(machado_rgb_matrix(Deficiency::Deutan, 0.3)[1], [0.125303, 0.847755, 0.026942]);
        assert_eq!(machado_rgb_matrix(Deficiency::Tritan, 1.0)[2], [0.004733, 0.691367, 0.3039]);
    }

    #[test]
    fn white_stays_nearly_white() {
        // Machado et al. normalise each matrix so that sRGB white maps to white (rows sum to 1,
        // to the table's 6 decimals).
        for d in Deficiency::ALL {
            for s in 0..=20 {
                let m = machado_rgb_matrix(d, s as f64 / 20.0);
                for row in m {
                    assert!((row.iter().sum::<f64>() - 1.0).abs() < 2e-6, "{d} {s}: {row:?}");
                }
            }
        }
    }
}
