//! Metamerism from the command line: a metameric pair built here (a grey and the grey plus a
//! metameric black of D65), written as a two-pixel ENVI reflectance cube, through `spectone spectrum
//! --pair` and `spectone compare --illuminant-a/-b`, each checked against colour-science.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::metamers::{reference, write_cube};

/// The pair's ΔE2000 under F11, as spectone prints it (4 decimals) and colour-science computes it
/// by its own integration below.
const F11_STATED: f64 = 8.352;

#[test]
fn spectrum_pair_gives_the_pair_delta_e_and_index_under_each_light() {
    let dir = tempfile::tempdir().unwrap();
    let cube = write_cube(dir.path());
    let out = common::run_ok(&[
        "spectrum".as_ref(),
        cube.as_os_str(),
        "--at".as_ref(),
        "0,0".as_ref(),
        "--pair".as_ref(),
        "1,0".as_ref(),
        "--lights".as_ref(),
        "d65,a,f11,e".as_ref(),
    ]);
    assert!(out.contains("band,lo_nm,centre_nm,hi_nm,first,second"), "{out}");
    let ours: Vec<(String, f64, f64)> = out
        .lines()
        .filter_map(|l| l.strip_prefix("# "))
        .filter_map(|l| {
            let (name, rest) = l.split_once(": ΔE2000 ")?;
            let (de, index) = rest.split_once(", index ")?;
            Some((name.to_string(), de.parse().ok()?, index.parse().ok()?))
        })
        .collect();
    assert_eq!(ours.iter().map(|r| r.0.as_str()).collect::<Vec<_>>(), ["d65", "a", "f11", "e"], "{out}");
    // A match under the reference (4 decimals printed), the stated values under A, F11 and E.
    assert_eq!((ours[0].1, ours[0].2), (0.0, 0.0), "{out}");
    let stated = [4.752, F11_STATED, 2.448];
    for (row, want) in ours[1..].iter().zip(stated) {
        assert!((row.1 - want).abs() < 2e-3, "{}: {} (stated {want}); {ours:?}", row.0, row.1);
    }
    let Some(reference) = reference("d65,a,f11,e") else { return };
    // The two integrations (exact bin weights here, a 0.01 nm trapezoid there) and the two D65
    // tables differ by ~1e-5 in XYZ: within 5e-3 in ΔE2000, and 1e-2 under F11, whose 5 nm
    // spikes the trapezoid's half-sample error at each bin edge weighs most (0.07 % of 8.35).
    for (mine, theirs) in ours.iter().zip(&reference) {
        let tolerance = if mine.0 == "f11" { 1e-2 } else { 5e-3 };
        assert!((mine.1 - theirs.1).abs() < tolerance, "{}: ours {} colour-science {}", mine.0, mine.1, theirs.1);
        assert!((mine.2 - theirs.1).abs() < tolerance, "{}: index {} vs {}", mine.0, mine.2, theirs.1);
    }
}

#[test]
fn compare_under_two_lights_maps_how_far_each_pixel_moves() {
    let dir = tempfile::tempdir().unwrap();
    let cube = write_cube(dir.path());
    let map = dir.path().join("map.png");
    let out = common::run_ok(&[
        "compare".as_ref(),
        cube.as_os_str(),
        cube.as_os_str(),
        "--illuminant-a".as_ref(),
        "d65".as_ref(),
        "--illuminant-b".as_ref(),
        "a".as_ref(),
        "--json".as_ref(),
        "-o".as_ref(),
        map.as_os_str(),
    ]);
    let field = |name: &str| -> f64 {
        let start = out.find(&format!("\"{name}\":")).unwrap_or_else(|| panic!("{name} in {out}")) + name.len() + 3;
        out[start..].split([',', '}']).next().unwrap().parse().unwrap()
    };
    // Both pixels move with the light: the metamer by far more than the grey (which, seen only
    // from 400 to 700 nm, is not quite the illuminant's white, so Bradford does not take it
    // exactly to D65's). Each against colour-science.
    let (mean, max) = (field("mean"), field("max"));
    assert!(map.exists());
    let Some(reference) = reference("a") else { return };
    let [grey, metamer] = reference[0].2;
    assert!(metamer > 10.0 * grey, "{grey} {metamer}");
    assert!((max - metamer).abs() < 5e-3, "ours {max}, colour-science {metamer}");
    assert!((2.0 * mean - max - grey).abs() < 5e-3, "grey: ours {}, colour-science {grey}", 2.0 * mean - max);
}

#[test]
fn metamerism_refuses_an_emissive_image() {
    let o = common::spectone(&["compare", "seed", "seed", "--illuminant-b", "a", "--size", "8x8"]);
    assert!(!o.status.success());
    let err = common::stderr(&o);
    assert!(err.contains("metamerism needs a reflectance image") && err.contains("seed scene"), "{err}");
}
