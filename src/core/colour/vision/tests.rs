use super::*;
use crate::core::colour::delta_e::{delta_e_2000, lab_from_xyz};
use crate::core::spectral::cone::lms_at;

fn vision(text: &str) -> Vision {
    text.parse().unwrap()
}

/// XYZ of a spectrum sampled at 1 nm by `observer` (a Riemann sum on the table's own grid).
fn xyz_of(observer: &Cmf, spectrum: impl Fn(f64) -> f64) -> [f64; 3] {
    // Trapezoids on the table's own 1 nm grid: exact for a constant spectrum.
    (390..=830).map(f64::from).fold([0.0; 3], |acc, l| {
        let (c, w) = (observer.at(l), if l == 390.0 || l == 830.0 { 0.5 } else { 1.0 });
        std::array::from_fn(|i| acc[i] + w * c[i] * spectrum(l))
    })
}

/// Smooth reflectances: one Gaussian bump or dip each, over the visible range.
fn test_spectra() -> Vec<Box<dyn Fn(f64) -> f64>> {
    let mut out: Vec<Box<dyn Fn(f64) -> f64>> = Vec::new();
    for centre in (420..=680).step_by(20).map(f64::from) {
        for width in [25.0, 60.0] {
            out.push(Box::new(move |l: f64| 0.1 + 0.8 * (-0.5 * ((l - centre) / width).powi(2)).exp()));
            out.push(Box::new(move |l: f64| 0.9 - 0.8 * (-0.5 * ((l - centre) / width).powi(2)).exp()));
        }
    }
    out
}

#[test]
fn parses_and_writes_its_text() {
    assert_eq!(vision("deutan"), Vision::dichromat(Deficiency::Deutan));
    assert_eq!(vision("protan:0.25").severity.value(), 0.25);
    assert_eq!(vision("tritan:1").to_string(), "tritan");
    assert_eq!(vision("protan:0.5").to_string(), "protan:0.5");
    assert_eq!("deutan:1.5".parse::<Vision>(), Err(VisionError::Severity("1.5".into())));
    assert_eq!("deutan:x".parse::<Vision>(), Err(VisionError::Severity("x".into())));
    assert_eq!("deutan:NaN".parse::<Vision>(), Err(VisionError::Severity("NaN".into())));
    assert!(matches!("green".parse::<Vision>(), Err(VisionError::Deficiency(_))));
    assert_eq!(Severity::new(-0.0).map(|s| s.value().to_bits()), Ok(0));
}

#[test]
fn severity_zero_is_the_cone_observer_itself() {
    for d in Deficiency::ALL {
        let prepared = Vision { severity: Severity::new(0.0).unwrap(), ..Vision::dichromat(d) }.for_spectra(None);
        assert!(matches!(prepared.step, VisionStep::None), "{d}");
        let normal = cone_observer(None, None);
        for nm in (390..=830).map(f64::from) {
            assert_eq!(prepared.observer.at(nm), normal.at(nm), "{d} at {nm} nm");
        }
    }
}

#[test]
fn the_neutral_axis_is_unchanged_from_the_spectra() {
    // Any severity: a grey reflector under the white the vision was prepared for keeps its XYZ.
    let white = PiecewiseLinear::constant(390.0, 830.0, 1.0).unwrap();
    for text in ["protan", "protan:0.4", "deutan", "deutan:0.7", "tritan", "tritan:0.5"] {
        let prepared = vision(text).for_spectra(Some(&white));
        let normal = xyz_of(&cone_observer(None, None), |_| 0.5);
        let seen = prepared.step.apply(xyz_of(&prepared.observer, |_| 0.5));
        for (a, b) in seen.iter().zip(normal) {
            assert!((a - b).abs() < 1e-9 * b, "{text}: {seen:?} vs {normal:?}");
        }
    }
}

/// Mean and largest ΔE2000 (white E) over [`test_spectra`] between two ways of seeing them.
fn distance(a: &SpectralVision, b: &SpectralVision) -> (f64, f64) {
    let white = xyz_of(&cone_observer(None, None), |_| 1.0);
    let spectra = test_spectra();
    let (mut sum, mut worst) = (0.0, 0.0_f64);
    for spectrum in &spectra {
        let p = a.step.apply(xyz_of(&a.observer, spectrum));
        let q = b.step.apply(xyz_of(&b.observer, spectrum));
        let de = delta_e_2000(lab_from_xyz(p, white), lab_from_xyz(q, white));
        sum += de;
        worst = worst.max(de);
    }
    (sum / spectra.len() as f64, worst)
}

#[test]
fn anomalous_severity_grows_toward_its_dichromat() {
    // Machado et al.'s largest shift (20 nm) leaves the L and M cones 7–9 nm apart, so their
    // observer at severity 1 is a strong anomalous trichromat, not the dichromat, and it moves
    // short-wavelength colours where Brettel's half-plane keeps them. The stated tolerance, from
    // the test reflectances (one bump or dip each, white E): the 20 nm observer is within a mean
    // ΔE2000 of 15 (protan 13.9, deutan 13.5) of the dichromat, closer than normal vision
    // (protan 19.1, deutan 17.7), and severity 0.5 is between the two (15.5, 14.8).
    let normal = Vision { severity: Severity::new(0.0).unwrap(), ..Vision::dichromat(Deficiency::Protan) };
    for (d, bound) in [(Deficiency::Protan, 15.0), (Deficiency::Deutan, 15.0)] {
        let dichromat = Vision::dichromat(d).for_spectra(None);
        let at = |s: f64| Vision { severity: Severity::new(s).unwrap(), ..Vision::dichromat(d) }.for_spectra(None);
        let (full, _) = distance(&at(0.999_999), &dichromat);
        let (half, _) = distance(&at(0.5), &dichromat);
        let (none, _) = distance(&normal.for_spectra(None), &dichromat);
        eprintln!("{d}: mean ΔE2000 to the dichromat: normal {none:.1}, severity 0.5 {half:.1}, 1 {full:.1}");
        assert!(full < bound && full < half && half < none, "{d}: {full} {half} {none}");
    }
}

#[test]
fn tritan_severity_blends_toward_the_dichromat() {
    let (full, half) = (vision("tritan").for_spectra(None), vision("tritan:0.5").for_spectra(None));
    let q = xyz_of(&full.observer, |l| if l < 480.0 { 1.0 } else { 0.1 });
    let (a, b) = (full.step.apply(q), half.step.apply(q));
    for i in 0..3 {
        assert!((b[i] - 0.5 * (a[i] + q[i])).abs() < 1e-9 * q[i].abs().max(1.0), "{i}");
    }
}

#[test]
fn anchors_survive_the_whole_spectral_path() {
    // Monochromatic light at an anchor, integrated and simulated, comes out as it went in.
    for d in Deficiency::ALL {
        let prepared = Vision::dichromat(d).for_spectra(None);
        for nm in d.anchors() {
            let xyz = mul(&XYZ_FROM_LMS, lms_at(nm));
            let seen = prepared.step.apply(xyz);
            for (a, b) in seen.iter().zip(xyz) {
                assert!((a - b).abs() < 1e-9, "{d} at {nm} nm: {seen:?} vs {xyz:?}");
            }
        }
    }
}

#[test]
fn the_matrix_path_uses_brettel_for_dichromats_and_machado_below() {
    assert!(matches!(vision("deutan").for_colour(), VisionStep::Lms { amount, .. } if amount == 1.0));
    let VisionStep::Matrix(m) = vision("deutan:0.3").for_colour() else { panic!("a matrix") };
    // D65 white (sRGB's) stays white: Machado's rows sum to 1.
    let white = Primaries::Srgb.space().xyz_from_rgb().map(|row| row.iter().sum::<f64>());
    for (a, b) in mul(&m, white).iter().zip(white) {
        assert!((a - b).abs() < 1e-5, "{a} vs {b}");
    }
}

#[test]
fn non_finite_pixels_stay_non_finite() {
    let image = XyzImage::new(2, 1, vec![[f32::NAN; 3], [0.2, 0.3, 0.4]]).unwrap();
    let out = vision("protan").for_colour().apply_image(&image);
    assert!(out.data()[0].iter().all(|v| v.is_nan()));
    assert!(out.data()[1].iter().all(|v| v.is_finite()));
}
