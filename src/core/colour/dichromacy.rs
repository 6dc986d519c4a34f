//! Dichromacy in LMS space: the missing cone's response is rebuilt from the other two, so that
//! every stimulus lands on a surface a dichromat and a normal observer see alike (Brettel,
//! Viénot & Mollon 1997, with its two half-planes; Viénot, Brettel & Mollon 1999, with one plane).

use crate::core::choice::named_choice;
use crate::core::spectral::cone::{lms_at, Cone};

/// Which cone class is missing (dichromacy) or anomalous (anomalous trichromacy).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum Deficiency {
    /// L cones: protanopia, protanomaly.
    Protan,
    /// M cones: deuteranopia, deuteranomaly (the most common). The default.
    #[default]
    Deutan,
    /// S cones: tritanopia, tritanomaly.
    Tritan,
}

impl Deficiency {
    /// Every deficiency, in menu order.
    pub const ALL: [Deficiency; 3] = [Deficiency::Protan, Deficiency::Deutan, Deficiency::Tritan];

    /// Command-line name.
    pub fn id(self) -> &'static str {
        match self {
            Deficiency::Protan => "protan",
            Deficiency::Deutan => "deutan",
            Deficiency::Tritan => "tritan",
        }
    }

    /// The cone this deficiency concerns.
    pub fn cone(self) -> Cone {
        match self {
            Deficiency::Protan => Cone::L,
            Deficiency::Deutan => Cone::M,
            Deficiency::Tritan => Cone::S,
        }
    }

    /// Brettel et al. (1997, §2.B)'s anchor wavelengths, nm: monochromatic lights that
    /// dichromats of this kind and normal observers see alike (475/575 nm for protans and
    /// deutans, 485/660 nm for tritans).
    pub fn anchors(self) -> [f64; 2] {
        match self {
            Deficiency::Protan | Deficiency::Deutan => [475.0, 575.0],
            Deficiency::Tritan => [485.0, 660.0],
        }
    }
}

named_choice!(Deficiency, "colour-vision deficiency");

/// How a dichromat's surface of colours is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum DichromacyModel {
    /// Brettel, Viénot & Mollon (1997): two half-planes through the neutral axis, one through
    /// each anchor wavelength. The default: both anchors are kept exactly.
    #[default]
    Brettel1997,
    /// Viénot, Brettel & Mollon (1999): one plane through the neutral axis. Here it is the
    /// plane halfway between Brettel's two (normal `n̂₁ − n̂₂`); the paper took the plane through
    /// a display's white, blue and yellow, which needs a display the spectra do not have.
    Vienot1999,
}

impl DichromacyModel {
    /// Every model, in menu order.
    pub const ALL: [DichromacyModel; 2] = [DichromacyModel::Brettel1997, DichromacyModel::Vienot1999];

    /// Command-line name.
    pub fn id(self) -> &'static str {
        match self {
            DichromacyModel::Brettel1997 => "brettel",
            DichromacyModel::Vienot1999 => "vienot",
        }
    }

    /// The paper, for menus and metadata.
    pub fn label(self) -> &'static str {
        match self {
            DichromacyModel::Brettel1997 => "Brettel, Viénot & Mollon 1997",
            DichromacyModel::Vienot1999 => "Viénot, Brettel & Mollon 1999",
        }
    }
}

named_choice!(DichromacyModel, "dichromacy model");

/// A dichromat's projection for one neutral white: the missing cone's response from the other
/// two, on the plane (or half-plane) the stimulus falls in.
#[derive(Debug, Clone, PartialEq)]
pub struct Dichromat {
    missing: usize,
    /// The planes' normals: `normals[0]` for stimuli on the first anchor's side of the
    /// separating plane, `normals[1]` for the others (equal for Viénot's single plane).
    normals: [[f64; 3]; 2],
    /// Normal of the plane through the neutral axis and the missing cone's axis, oriented so that
    /// the first anchor is on its positive side. Moving along a confusion line (the missing
    /// cone's axis) never crosses it.
    separation: [f64; 3],
}

impl Dichromat {
    /// The projection of `deficiency` by `model` around `white_lms`, the LMS of the neutral
    /// stimulus (Brettel et al. used equal-energy E).
    ///
    /// Brettel 1997, §2.B: each half-plane is spanned by the neutral axis and one anchor, so its
    /// normal is `n = E × A`; a stimulus Q keeps its two seen cone responses and gets the third
    /// from `n · Q' = 0`, e.g. for a protan `L' = −(n_M·M + n_S·S)/n_L`.
    pub fn new(deficiency: Deficiency, model: DichromacyModel, white_lms: [f64; 3]) -> Self {
        let missing = deficiency.cone().index();
        let anchors = deficiency.anchors().map(lms_at);
        let mut normals = anchors.map(|a| cross(white_lms, a));
        let mut axis = [0.0; 3];
        axis[missing] = 1.0;
        let mut separation = cross(white_lms, axis);
        if dot(separation, anchors[0]) < 0.0 {
            separation = separation.map(|v| -v);
        }
        if model == DichromacyModel::Vienot1999 {
            let [a, b] = normals.map(unit);
            let single = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
            normals = [single, single];
        }
        Self { missing, normals, separation }
    }

    /// The LMS a normal observer would need to see what the dichromat sees in `lms`.
    ///
    /// A plane that has no component along the missing cone (a degenerate white, e.g. black)
    /// leaves the stimulus as it is.
    pub fn project(&self, lms: [f64; 3]) -> [f64; 3] {
        let n = if dot(lms, self.separation) >= 0.0 { self.normals[0] } else { self.normals[1] };
        let m = self.missing;
        if n[m].abs() < 1e-300 || !n[m].is_finite() {
            return lms;
        }
        let (j, k) = ((m + 1) % 3, (m + 2) % 3);
        let mut out = lms;
        out[m] = -(n[j] * lms[j] + n[k] * lms[k]) / n[m];
        out
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    if n > 0.0 {
        a.map(|v| v / n)
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectral::cone::lms_of;

    const MODELS: [DichromacyModel; 2] = DichromacyModel::ALL;

    fn close(a: [f64; 3], b: [f64; 3], tolerance: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tolerance * y.abs().max(1e-12))
    }

    #[test]
    fn the_neutral_axis_is_unchanged() {
        let white = lms_of(None);
        for d in Deficiency::ALL {
            for model in MODELS {
                let p = Dichromat::new(d, model, white);
                for scale in [1e-4, 0.18, 1.0, 250.0] {
                    let grey = white.map(|v| v * scale);
                    assert!(close(p.project(grey), grey, 1e-12), "{d} {model} {scale}");
                }
            }
        }
    }

    #[test]
    fn brettels_anchor_wavelengths_are_unchanged() {
        let white = lms_of(None);
        for d in Deficiency::ALL {
            let p = Dichromat::new(d, DichromacyModel::Brettel1997, white);
            for nm in d.anchors() {
                for energy in [0.01, 1.0, 40.0] {
                    let q = lms_at(nm).map(|v| v * energy);
                    assert!(close(p.project(q), q, 1e-12), "{d} at {nm} nm: {:?} vs {q:?}", p.project(q));
                }
            }
        }
    }

    #[test]
    fn the_two_anchors_lie_on_opposite_sides() {
        // Otherwise one half-plane would serve both and Brettel's model would be Viénot's.
        let white = lms_of(None);
        for d in Deficiency::ALL {
            let p = Dichromat::new(d, DichromacyModel::Brettel1997, white);
            let [a, b] = d.anchors().map(lms_at);
            assert!(dot(a, p.separation) > 0.0 && dot(b, p.separation) < 0.0, "{d}");
        }
    }

    #[test]
    fn every_colour_on_a_confusion_line_maps_to_one_colour() {
        let white = lms_of(None);
        for d in Deficiency::ALL {
            let m = d.cone().index();
            for model in MODELS {
                let p = Dichromat::new(d, model, white);
                for start in [[0.3, 0.2, 0.1], [0.05, 0.4, 0.6], [0.7, 0.5, 0.01], [0.2, 0.2, 0.9]] {
                    let seen = p.project(start);
                    for t in [-0.5, -0.1, 0.05, 0.3, 2.0] {
                        let mut q = start;
                        q[m] += t;
                        assert!(close(p.project(q), seen, 1e-12), "{d} {model} {start:?} + {t}");
                    }
                    // The projection is idempotent: a dichromat's colour is already one.
                    assert!(close(p.project(seen), seen, 1e-12), "{d} {model}");
                }
            }
        }
    }

    #[test]
    fn vienots_plane_is_close_to_both_anchors() {
        // One plane cannot hold both anchors; the halfway plane changes the missing cone's
        // response at each by this much (relative), which is why Brettel is the default.
        let white = lms_of(None);
        for (d, worst) in [(Deficiency::Protan, 0.08), (Deficiency::Deutan, 0.08), (Deficiency::Tritan, 0.5)] {
            let p = Dichromat::new(d, DichromacyModel::Vienot1999, white);
            let m = d.cone().index();
            for nm in d.anchors() {
                let q = lms_at(nm);
                let change = (p.project(q)[m] - q[m]).abs() / q.iter().cloned().fold(0.0, f64::max);
                assert!(change < worst, "{d} at {nm} nm: {change}");
            }
        }
    }

    #[test]
    fn names_parse() {
        assert_eq!("tritan".parse::<Deficiency>(), Ok(Deficiency::Tritan));
        assert_eq!("vienot".parse::<DichromacyModel>(), Ok(DichromacyModel::Vienot1999));
        assert!("protanope".parse::<Deficiency>().unwrap_err().to_string().contains("protan, deutan, tritan"));
    }
}
