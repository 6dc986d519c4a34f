//! Batches (`spectone render|xyz|convert A B … -o TEMPLATE`, `--from-list`, `--jobs`, `--shard`)
//! through the built binary: outputs named by the template, each written once across shards, a
//! rerun skips, `--force` rewrites, a bad input fails alone and is listed, and every refusal.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::sample;
use std::collections::BTreeSet;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// Exit code, stdout, stderr.
fn run<I, S>(args: I) -> (Option<i32>, String, String)
where
    I: IntoIterator<Item = S>,
    S: Into<OsString>,
{
    let args: Vec<OsString> = args.into_iter().map(Into::into).collect();
    let out = common::spectone_command().args(&args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn os(p: &Path) -> OsString {
    p.as_os_str().to_owned()
}

/// The file names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| d.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect())
        .unwrap_or_default();
    names.sort();
    names
}

/// The files a run reports as written (`wrote PATH (…`).
fn written(stdout: &str) -> BTreeSet<String> {
    stdout.lines().filter_map(|l| l.strip_prefix("wrote ")).map(|l| l.split(" (").next().unwrap().to_string()).collect()
}

/// X, Y, Z of an XYZ EXR written by `spectone xyz`, per pixel.
fn read_xyz(path: &Path) -> (usize, usize, Vec<[f32; 3]>) {
    let image = exr::prelude::read_first_flat_layer_from_file(path).unwrap();
    let layer = image.layer_data;
    let names: Vec<String> = layer.channel_data.list.iter().map(|c| c.name.to_string()).collect();
    assert_eq!(names, ["X", "Y", "Z"], "{}", path.display());
    let planes: Vec<Vec<f32>> =
        layer.channel_data.list.iter().map(|c| c.sample_data.values_as_f32().collect()).collect();
    let pixels = (0..planes[0].len()).map(|i| [planes[0][i], planes[1][i], planes[2][i]]).collect();
    (layer.size.x(), layer.size.y(), pixels)
}

/// Every channel of an EXR's first layer: name and values.
fn spectral_channels(path: &Path) -> Vec<(String, Vec<f32>)> {
    let image = exr::prelude::read_first_flat_layer_from_file(path).unwrap();
    image
        .layer_data
        .channel_data
        .list
        .iter()
        .map(|c| (c.name.to_string(), c.sample_data.values_as_f32().collect()))
        .collect()
}

/// Copies of D65.exr (1×1) named `f1.exr` … `fN.exr` in `dir`, and a list file naming them.
fn frames(dir: &Path, n: usize) -> (Vec<PathBuf>, PathBuf) {
    let files: Vec<PathBuf> = (1..=n)
        .map(|i| {
            let f = dir.join(format!("f{i}.exr"));
            std::fs::copy(sample("D65.exr"), &f).unwrap();
            f
        })
        .collect();
    let list = dir.join("frames.txt");
    let text: String = files.iter().map(|f| format!("{}\n", f.display())).collect();
    std::fs::write(&list, format!("# the frames\n\n{text}")).unwrap();
    (files, list)
}

#[test]
fn several_inputs_fill_the_template_and_match_single_renders() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let inputs = ["D65.exr", "Ohta1997.exr", "Polarised.exr"].map(sample);
    let template = out.join("{stem}_{index:2}_k{k}.png");
    let mut args = vec![OsString::from("render")];
    args.extend(inputs.iter().map(|p| os(p)));
    args.extend(["--k".into(), "0.5".into(), "-o".into(), os(&template)]);
    // A batch creates its output folders.
    let (code, stdout, stderr) = run(&args);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(names(&out), ["D65_01_k0.5.png", "Ohta1997_02_k0.5.png", "Polarised_03_k0.5.png"]);
    assert!(stdout.contains("render: 3 written, 0 skipped, 0 failed"), "{stdout}");
    // Each batch output is the single-file command's output, byte for byte (same settings, same
    // source name in the PNG's text chunks), and decodes to the input's size.
    for (input, name) in inputs.iter().zip(names(&out)) {
        let single = dir.path().join("single.png");
        let (code, _, stderr) =
            run([os(Path::new("render")), os(input), "--k".into(), "0.5".into(), "-o".into(), os(&single)]);
        assert_eq!(code, Some(0), "{stderr}");
        let batch = std::fs::read(out.join(&name)).unwrap();
        assert_eq!(batch, std::fs::read(&single).unwrap(), "{name}");
        std::fs::remove_file(&single).unwrap();
        let decoded = image::load_from_memory(&batch).unwrap();
        let expected = match name.as_str() {
            n if n.starts_with("D65") => (1, 1),
            n if n.starts_with("Ohta") => (6, 4),
            _ => (32, 32),
        };
        assert_eq!((decoded.width(), decoded.height()), expected, "{name}");
    }
}

#[test]
fn two_shards_write_each_output_once_and_a_rerun_skips_everything() {
    let dir = tempfile::tempdir().unwrap();
    let (files, list) = frames(dir.path(), 5);
    let out = dir.path().join("xyz");
    std::fs::create_dir(&out).unwrap();
    let template = out.join("{stem}.xyz.exr");
    let shard = |i: &str, extra: &[&str]| {
        let mut args: Vec<OsString> =
            vec!["xyz".into(), "--from-list".into(), os(&list), "-o".into(), os(&template), "--shard".into(), i.into()];
        args.extend(extra.iter().map(OsString::from));
        run(args)
    };
    let expected = |stems: &[usize]| -> BTreeSet<String> {
        stems.iter().map(|i| out.join(format!("f{i}.xyz.exr")).display().to_string()).collect()
    };
    let (c1, first, e1) = shard("1/2", &[]);
    let (c2, second, e2) = shard("2/2", &["--jobs", "2"]);
    assert_eq!((c1, c2), (Some(0), Some(0)), "{e1}{e2}");
    assert_eq!(written(&first), expected(&[1, 3, 5]), "{first}");
    assert_eq!(written(&second), expected(&[2, 4]), "{second}");
    assert!(first.contains("shard 1/2: 3 of 5 inputs"), "{first}");
    assert_eq!(names(&out).len(), 5);
    // Every output is a valid XYZ image of its 1×1 input, the same for all copies.
    let reference = read_xyz(&out.join("f1.xyz.exr"));
    assert_eq!((reference.0, reference.1), (1, 1));
    for i in 2..=5 {
        assert_eq!(read_xyz(&out.join(format!("f{i}.xyz.exr"))), reference);
    }
    // A rerun of both shards writes nothing and says so.
    let stamp = |i: usize| std::fs::metadata(out.join(format!("f{i}.xyz.exr"))).unwrap().modified().unwrap();
    let before: Vec<_> = (1..=5).map(stamp).collect();
    for (i, n) in [("1/2", 3), ("2/2", 2)] {
        let (code, stdout, stderr) = shard(i, &[]);
        assert_eq!(code, Some(0), "{stderr}");
        assert!(written(&stdout).is_empty(), "{stdout}");
        assert_eq!(stdout.matches("exists (use --force to overwrite)").count(), n, "{stdout}");
        assert!(stdout.contains(&format!("0 written, {n} skipped, 0 failed")), "{stdout}");
    }
    assert_eq!((1..=5).map(stamp).collect::<Vec<_>>(), before);
    // --force rewrites: a clobbered output is valid again.
    std::fs::write(out.join("f3.xyz.exr"), b"not an exr").unwrap();
    let (code, stdout, stderr) = shard("1/2", &["--force"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(written(&stdout), expected(&[1, 3, 5]));
    assert_eq!(read_xyz(&out.join("f3.xyz.exr")), reference);
    assert!(files.iter().all(|f| f.is_file()));
}

#[test]
fn a_bad_file_fails_alone_is_listed_and_the_others_are_complete() {
    let dir = tempfile::tempdir().unwrap();
    let truncated = dir.path().join("truncated.exr");
    let cornell = std::fs::read(sample("cornell_box_31.exr")).unwrap();
    std::fs::write(&truncated, &cornell[..cornell.len() / 2]).unwrap();
    let missing = dir.path().join("missing.exr");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let (code, stdout, stderr) = run([
        os(Path::new("xyz")),
        os(&sample("Ohta1997.exr")),
        os(&truncated),
        os(&missing),
        os(&sample("cornell_box_31.exr")),
        "-o".into(),
        os(&out.join("{stem}.exr")),
        "--jobs".into(),
        "2".into(),
    ]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(stderr.contains("spectone: error: 2 of 4 inputs failed:"), "{stderr}");
    for bad in [&truncated, &missing] {
        let line = stderr.lines().find(|l| l.starts_with(&format!("  {}: ", bad.display())));
        assert!(line.is_some(), "no failure line for {} in\n{stderr}", bad.display());
        // The input is named once: the reason does not repeat the path.
        assert_eq!(line.unwrap().matches(&bad.display().to_string()).count(), 1, "{stderr}");
    }
    assert!(stdout.contains("xyz: 2 written, 0 skipped, 2 failed"), "{stdout}");
    // Only the good outputs exist: nothing partial, no temporary files.
    assert_eq!(names(&out), ["Ohta1997.exr", "cornell_box_31.exr"]);
    // The cornell box against the reference XYZ the sample ships (computed in Python with
    // colour-science from the stored values), as tests/exr_files.rs checks the reader.
    let (w, h, xyz) = read_xyz(&out.join("cornell_box_31.exr"));
    assert_eq!((w, h), (256, 256));
    let file = std::fs::File::open(sample("cornell_box_31.xyz.npy")).unwrap();
    let reference: Vec<f64> = npyz::NpyFile::new(std::io::BufReader::new(file)).unwrap().into_vec().unwrap();
    let worst = xyz
        .iter()
        .zip(reference.chunks_exact(3))
        .flat_map(|(p, r)| (0..3).map(move |c| (f64::from(p[c]) - r[c]).abs() / (r[c].abs() + 1e-3)))
        .fold(0.0f64, f64::max);
    assert!(worst < 2e-6, "worst relative error {worst}");
    // Ohta1997 dark skin (x=0, y=0) against samples/README.md's plain sum (D65, white Y = 1),
    // which differs from exact integration in the 3rd–4th decimal.
    let (_, _, ohta) = read_xyz(&out.join("Ohta1997.exr"));
    for (got, want) in ohta[0].iter().zip([0.1102, 0.0972, 0.0609]) {
        assert!((f64::from(*got) - want).abs() < 2e-3, "{:?}", ohta[0]);
    }
}

#[test]
fn an_existing_output_is_an_error_alone_and_skipped_in_a_batch() {
    let dir = tempfile::tempdir().unwrap();
    let output = dir.path().join("d65.exr");
    let single = || run([os(Path::new("xyz")), os(&sample("D65.exr")), "-o".into(), os(&output)]);
    assert_eq!(single().0, Some(0));
    let (code, _, stderr) = single();
    assert_eq!(code, Some(1));
    assert!(stderr.contains("already exists (use --force to overwrite)"), "{stderr}");
    // The same single input through a list is a batch: skipped, exit 0.
    let list = dir.path().join("one.txt");
    std::fs::write(&list, format!("{}\n", sample("D65.exr").display())).unwrap();
    let (code, stdout, stderr) = run([os(Path::new("xyz")), "--from-list".into(), os(&list), "-o".into(), os(&output)]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains(&format!("skipped {}", sample("D65.exr").display())), "{stdout}");
}

#[test]
fn from_list_errors_name_the_list_and_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out/{stem}.exr");
    let xyz_list = |list: &Path| run([os(Path::new("xyz")), "--from-list".into(), os(list), "-o".into(), os(&out)]);
    let absent = dir.path().join("absent.txt");
    let (code, _, stderr) = xyz_list(&absent);
    assert_eq!(code, Some(1));
    assert!(stderr.contains(&format!("--from-list {}: ", absent.display())), "{stderr}");
    let empty = dir.path().join("empty.txt");
    std::fs::write(&empty, "# nothing yet\n\n").unwrap();
    let (code, _, stderr) = xyz_list(&empty);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("no inputs (only blank lines and # comments)"), "{stderr}");
    let binary = dir.path().join("binary.txt");
    std::fs::write(&binary, b"# ok\n\xff\xfe\n").unwrap();
    let (code, _, stderr) = xyz_list(&binary);
    assert_eq!(code, Some(1));
    assert!(stderr.contains(&format!("--from-list {} line 2: not UTF-8 text", binary.display())), "{stderr}");
    // A listed file that does not exist fails alone, named with its list line.
    let list = dir.path().join("list.txt");
    std::fs::write(
        &list,
        format!("# frames\n{}\n\n{}\n", sample("D65.exr").display(), dir.path().join("nope.exr").display()),
    )
    .unwrap();
    let (code, _, stderr) = xyz_list(&list);
    assert_eq!(code, Some(1));
    let named = format!("  {} ({} line 4): ", dir.path().join("nope.exr").display(), list.display());
    assert!(stderr.contains(&named), "{stderr}");
    assert_eq!(names(&dir.path().join("out")), ["D65.exr"]);
}

#[test]
fn two_inputs_writing_one_file_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["a", "b"] {
        std::fs::create_dir(dir.path().join(sub)).unwrap();
        std::fs::copy(sample("D65.exr"), dir.path().join(sub).join("x.exr")).unwrap();
    }
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let (a, b) = (dir.path().join("a/x.exr"), dir.path().join("b/x.exr"));
    for template in [out.join("{stem}.png"), out.join("same.png")] {
        let (code, _, stderr) = run([os(Path::new("render")), os(&a), os(&b), "-o".into(), os(&template)]);
        assert_eq!(code, Some(1));
        let both = format!("for two inputs: {} and {}", a.display(), b.display());
        assert!(stderr.contains(&both) && stderr.contains(&template.display().to_string()), "{stderr}");
        assert!(names(&out).is_empty());
    }
    // An output that is an input is refused too.
    let (code, _, stderr) =
        run([os(Path::new("convert")), os(&a), os(&b), "-o".into(), os(&dir.path().join("a/{stem}.exr"))]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains(&format!("would overwrite the input {}", a.display())), "{stderr}");
    // {index} separates them.
    let (code, _, stderr) =
        run([os(Path::new("render")), os(&a), os(&b), "-o".into(), os(&out.join("{stem}_{index}.png"))]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(names(&out), ["x_1.png", "x_2.png"]);
}

#[test]
fn bad_templates_shards_and_jobs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d65 = os(&sample("D65.exr"));
    let ohta = os(&sample("Ohta1997.exr"));
    let refused = |args: Vec<OsString>, code: i32, text: &str| {
        let (got, _, stderr) = run(args.clone());
        assert_eq!(got, Some(code), "{args:?}: {stderr}");
        assert!(stderr.contains(text), "{args:?}: `{text}` not in\n{stderr}");
    };
    let o = |t: &str| os(&dir.path().join(t));
    refused(
        vec!["render".into(), d65.clone(), ohta.clone(), "-o".into(), o("{name}.png")],
        1,
        "unknown placeholder `{name}`",
    );
    refused(vec!["render".into(), d65.clone(), "-o".into(), o("{stem.png")], 1, "unmatched `{`");
    refused(
        vec!["xyz".into(), d65.clone(), ohta.clone(), "-o".into(), o("{stem}_{k}.exr")],
        1,
        "`spectone xyz` has none",
    );
    let batch = |flag: &str, value: &str| {
        vec!["xyz".into(), d65.clone(), ohta.clone(), "-o".into(), o("{stem}.exr"), flag.into(), value.into()]
    };
    refused(batch("--shard", "0/2"), 2, "shards count from 1, so I must be 1–2");
    refused(batch("--shard", "3/2"), 2, "shards count from 1, so I must be 1–2");
    refused(batch("--shard", "1/0"), 2, "the number of shards N must be at least 1");
    refused(batch("--shard", "half"), 2, "is not I/N");
    refused(batch("--jobs", "0"), 2, "--jobs");
    refused(batch("--jobs", "many"), 2, "--jobs");
    // convert: several inputs need -o.
    refused(vec!["convert".into(), d65.clone(), ohta.clone(), o("c.exr")], 1, "-o TEMPLATE");
    assert!(names(dir.path()).is_empty());
}

#[test]
fn convert_runs_over_several_inputs_and_keeps_in_out_for_one() {
    let dir = tempfile::tempdir().unwrap();
    let (code, _, stderr) = run([
        os(Path::new("convert")),
        os(&sample("D65.exr")),
        os(&sample("Ohta1997.exr")),
        "-o".into(),
        os(&dir.path().join("{stem}.spectral.exr")),
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(names(dir.path()), ["D65.spectral.exr", "Ohta1997.spectral.exr"]);
    let ohta = exr::prelude::read_first_flat_layer_from_file(dir.path().join("Ohta1997.spectral.exr")).unwrap();
    let bands = ohta.layer_data.channel_data.list.iter().filter(|c| c.name.to_string().starts_with("T.")).count();
    assert_eq!((ohta.layer_data.size.x(), ohta.layer_data.size.y(), bands), (6, 4, 16));
    // One input, positional output, exactly as before.
    let single = dir.path().join("single.exr");
    let (code, _, stderr) = run([os(Path::new("convert")), os(&sample("Ohta1997.exr")), os(&single)]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(spectral_channels(&single), spectral_channels(&dir.path().join("Ohta1997.spectral.exr")));
}

#[test]
fn parallel_jobs_write_what_one_job_writes() {
    let dir = tempfile::tempdir().unwrap();
    let inputs = ["D65.exr", "Ohta1997.exr", "Polarised.exr", "cornell_box_31.exr"].map(sample);
    for jobs in ["1", "3"] {
        let out = dir.path().join(format!("jobs{jobs}"));
        std::fs::create_dir(&out).unwrap();
        let mut args = vec![OsString::from("render")];
        args.extend(inputs.iter().map(|p| os(p)));
        args.extend([
            "--k".into(),
            "auto".into(),
            "-o".into(),
            os(&out.join("{stem}_{k}.png")),
            "--jobs".into(),
            jobs.into(),
        ]);
        let (code, stdout, stderr) = run(args);
        assert_eq!(code, Some(0), "{stderr}");
        assert!(stdout.contains(&format!("render: 4 inputs, {jobs} at a time")), "{stdout}");
    }
    let (one, three) = (dir.path().join("jobs1"), dir.path().join("jobs3"));
    assert_eq!(names(&one), names(&three));
    assert_eq!(names(&one).len(), 4);
    for name in names(&one) {
        assert!(name.ends_with("_auto.png"), "{name}");
        assert_eq!(std::fs::read(one.join(&name)).unwrap(), std::fs::read(three.join(&name)).unwrap(), "{name}");
    }
}

#[test]
fn the_default_job_count_counts_what_each_job_holds() {
    // cornell: 256 × 256 × 31 FLOAT, ZIP (16 lines a block). Streaming (`xyz`, `render`) holds the
    // XYZ image (12 B a pixel) with a lock per row (a `Mutex` of a slice, 24 B on a 64-bit
    // target), per worker (one per core) 2 blocks of 256·16·31·4 bytes (the chunk read, the
    // decoded block) and a row of 256·31·4; `render` adds 3 B a pixel of 8-bit code values and
    // as much of PNG's stream; `convert` holds the whole cube: 31·4 decoded + 31·4 as f32 + 40 B
    // a pixel. Every job adds 32 MiB of buffers.
    let workers = std::thread::available_parallelism().unwrap().get() as u64;
    let streaming = 256 * 256 * 12 + 256 * 24 + 2 * workers * 507_904 + workers * 31_744;
    let overhead = 32 << 20;
    let dir = tempfile::tempdir().unwrap();
    let inputs = [dir.path().join("a.exr"), dir.path().join("b.exr")];
    for input in &inputs {
        std::fs::copy(sample("cornell_box_31.exr"), input).unwrap();
    }
    for (command, output, figure) in [
        ("xyz", "{stem}.xyz.exr", streaming + overhead),
        ("render", "{stem}.png", streaming + 256 * 256 * 6 + overhead),
        ("convert", "{stem}.copy.exr", 256 * 256 * (31 * 4 + 31 * 4 + 40) + overhead),
    ] {
        let mut args: Vec<OsString> = vec![command.into()];
        args.extend(inputs.iter().map(|p| os(p)));
        args.extend(["-o".into(), os(&dir.path().join(output))]);
        let (code, stdout, stderr) = run(args);
        assert_eq!(code, Some(0), "{command}: {stderr}");
        let mib = format!("{:.1} MiB", figure as f64 / (1u64 << 20) as f64);
        assert!(stdout.contains(&format!("the largest job needs up to {mib} of the")), "{command}, {mib}: {stdout}");
    }
}
