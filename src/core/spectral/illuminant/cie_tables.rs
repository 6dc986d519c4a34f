//! The tabulated CIE illuminants other than D65 and A: the daylights D50, D55, D75, the
//! fluorescent lamps F1–F12 and the LED series (CIE 015:2018 Tables 5, 10 and 11, from
//! `data/`, see `data/SOURCES.md`). A table's column in its CSV file is named by the
//! illuminant's id, so the name is written once.

use std::fmt;

use crate::core::spectral::spectrum::PiecewiseLinear;
use crate::core::spectral::tabulated::parse_table;

/// One tabulated CIE illuminant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum CieTable {
    /// Daylight D50 (CCT ≈ 5003 K), 300–780 nm at 5 nm.
    D50,
    /// Daylight D55 (CCT ≈ 5503 K).
    D55,
    /// Daylight D75 (CCT ≈ 7504 K).
    D75,
    /// Fluorescent F1 … F12 (F2 cool white, F7 broadband daylight, F11 narrow triband), 380–780 nm.
    F(Fluorescent),
    /// The LED series: phosphor-converted blue LED-B1 … B5, hybrid LED-BH1, RGB mix LED-RGB1,
    /// violet-pumped LED-V1, V2, 380–780 nm at 5 nm.
    Led(Led),
}

/// CIE fluorescent illuminants F1–F12 (the number).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub struct Fluorescent(u8);

impl Fluorescent {
    /// F11, the narrow-band triphosphor lamp of shops and offices (CIE 015:2018 Table 10.3).
    pub const F11: Fluorescent = Fluorescent(11);
}

/// CIE LED illuminants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum Led {
    B1,
    B2,
    B3,
    B4,
    B5,
    Bh1,
    Rgb1,
    V1,
    V2,
}

impl Led {
    /// All of them, in CIE 015:2018's order.
    pub const ALL: [Led; 9] = [Led::B1, Led::B2, Led::B3, Led::B4, Led::B5, Led::Bh1, Led::Rgb1, Led::V1, Led::V2];
}

impl CieTable {
    /// Every table, in menu order.
    pub fn all() -> impl Iterator<Item = CieTable> {
        [CieTable::D50, CieTable::D55, CieTable::D75]
            .into_iter()
            .chain((1..=12).map(|n| CieTable::F(Fluorescent(n))))
            .chain(Led::ALL.into_iter().map(CieTable::Led))
    }

    /// The table's id (`d50`, `f11`, `led-b3`): its column name in `data/` and its name on the
    /// command line.
    pub fn id(self) -> String {
        match self {
            CieTable::D50 => "d50".into(),
            CieTable::D55 => "d55".into(),
            CieTable::D75 => "d75".into(),
            CieTable::F(Fluorescent(n)) => format!("f{n}"),
            CieTable::Led(led) => {
                let tail = match led {
                    Led::B1 => "b1",
                    Led::B2 => "b2",
                    Led::B3 => "b3",
                    Led::B4 => "b4",
                    Led::B5 => "b5",
                    Led::Bh1 => "bh1",
                    Led::Rgb1 => "rgb1",
                    Led::V1 => "v1",
                    Led::V2 => "v2",
                };
                format!("led-{tail}")
            }
        }
    }

    /// The table whose id is `name` (any case).
    pub fn parse(name: &str) -> Option<CieTable> {
        let name = name.to_ascii_lowercase();
        CieTable::all().find(|t| t.id() == name)
    }

    /// The relative spectral power distribution, linear between the 5 nm samples, 0 outside.
    pub fn spectrum(self) -> PiecewiseLinear {
        let (file, text) = match self {
            CieTable::D50 | CieTable::D55 | CieTable::D75 => {
                ("illuminant_d_named.csv", include_str!("../../../../data/illuminant_d_named.csv"))
            }
            CieTable::F(_) => ("illuminant_f.csv", include_str!("../../../../data/illuminant_f.csv")),
            CieTable::Led(_) => ("illuminant_led.csv", include_str!("../../../../data/illuminant_led.csv")),
        };
        // The tables are compiled in and every column is checked by `every_table_is_there`: a
        // failure here is a build defect, not user input.
        let table = parse_table(file, text).expect("embedded illuminant table is valid");
        let id = self.id();
        let column = table.names().iter().position(|n| *n == id).expect("every CieTable has its column");
        PiecewiseLinear::new(table.lambda().to_vec(), table.columns()[column].clone())
            .expect("a parsed table column is a spectrum")
    }
}

impl fmt::Display for CieTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.id())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_table_is_there() {
        assert_eq!(CieTable::all().count(), 3 + 12 + 9);
        for t in CieTable::all() {
            let s = t.spectrum();
            assert_eq!(CieTable::parse(&t.id().to_uppercase()), Some(t));
            let (lo, hi) = s.domain();
            assert!(lo <= 380.0 && hi == 780.0, "{t}: {lo}–{hi}");
        }
        assert_eq!(CieTable::parse("f13"), None);
        assert_eq!(CieTable::parse("led-b6"), None);
    }

    #[test]
    fn tables_have_their_published_values() {
        // Read back from data/ (colour-science 0.4.7's transcription of CIE 015:2018): F2 and
        // F11 at the mercury line 435 nm and the 545 nm terbium peak, LED-B3's blue pump peak
        // at 450 nm; the independent check is the white points in tests/illuminants.rs.
        let f = |n| CieTable::F(Fluorescent(n)).spectrum();
        assert_eq!(f(2).eval(435.0), 34.98);
        assert_eq!(f(11).eval(545.0), 72.84);
        assert_eq!(CieTable::Led(Led::B3).spectrum().eval(450.0), 18.87);
        assert_eq!(CieTable::D50.spectrum().eval(560.0), 100.0);
    }
}
