//! `spectone table`: the original page's k-table — for each k a PNG and a JPEG, an
//! `index.html` laid out like the page (rows k | jpg | png), and a labelled contact sheet.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::LazyLock;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;

use super::look::LookArgs;
use super::parse::announced_k;
use super::render::{ensure_dir, export_options, exposure_line, report_written};
use super::{progress, ImageWriteArgs, InputArgs};
use crate::core::colour::exposure::Exposure;
use crate::core::look::KChoice;
use crate::core::pipeline::{Pipeline, Request};
use crate::core::render::display::{DisplayImage, EXPORT_INVALID};
use crate::core::render::export::{
    export_image, export_rgb8_png, k_table_file, write_atomically, EncodeError, SEED_KS,
};

/// The seven k values of the original page as a `--k` list.
static SEED_K_LIST: LazyLock<String> =
    LazyLock::new(|| SEED_KS.iter().map(f64::to_string).collect::<Vec<_>>().join(","));

/// Arguments of `spectone table`.
#[derive(Debug, Args)]
pub struct TableArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Comma-separated k values; file names use k as written (`k_0.005.png`). `auto` allowed.
    #[arg(long, default_value = SEED_K_LIST.as_str(), value_delimiter = ',', allow_hyphen_values = true, value_parser = super::parse::labelled_k)]
    k: Vec<(String, KChoice)>,
    #[command(flatten)]
    look: LookArgs,
    #[command(flatten)]
    write: ImageWriteArgs,
    /// Output folder (created if missing).
    #[arg(short, long)]
    output: PathBuf,
}

/// Runs `spectone table`.
pub fn run(args: &TableArgs) -> Result<()> {
    ensure_dir(&args.output)?;
    let input = args.input.input();
    let mut pipeline = Pipeline::new();
    let (_, file_exposure) = pipeline.source(&input)?;
    let exposure = args.look.exposure(file_exposure);
    if exposure != Exposure::NONE {
        println!("{}", exposure_line(exposure, file_exposure, args.look.exposure.is_some()));
    }
    pipeline.xyz(&input, &args.input.xyz_options())?;
    let bar = progress(args.k.len() as u64, "k-table");
    let mut rendered = Vec::new();
    for (label, choice) in &args.k {
        let chosen = choice.resolve(&mut pipeline, &input, &args.input.xyz_options(), args.look.key, exposure)?;
        let k = announced_k(chosen, &input);
        let settings = args.look.settings(k, exposure, args.input.xyz.observer)?;
        let request =
            Request { input: input.clone(), xyz: args.input.xyz_options(), settings, exposure_from_file: false };
        let frame = pipeline.display_image(&request)?;
        let options = export_options(&args.write, &frame.settings, &request.xyz, &input.name());
        for ext in ["png", "jpg"] {
            let started = Instant::now();
            let path = k_table_file(&args.output, label, ext);
            let size = export_image(&frame.image, &path, &options)?;
            bar.suspend(|| report_written(&path, size, started, &frame.stats));
        }
        rendered.push((label.clone(), frame.image));
        bar.inc(1);
    }
    bar.finish_and_clear();

    let index = args.output.join("index.html");
    let labels: Vec<&str> = rendered.iter().map(|(l, _)| l.as_str()).collect();
    let html = index_html(&input.name(), &labels);
    write_atomically(&index, args.write.force, |f| f.write_all(html.as_bytes()).map_err(EncodeError::from))?;
    println!("wrote {}", index.display());

    let sheet = args.output.join("contact_sheet.png");
    let (size, pixels) = contact_sheet(&rendered).context("drawing the contact sheet")?;
    export_rgb8_png(&sheet, size, &pixels, &[("Software".into(), "spectone".into())], args.write.force)?;
    println!("wrote {} ({}×{})", sheet.display(), size.0, size.1);
    Ok(())
}

/// The page's table: one row per k with its JPEG and PNG, linked relatively (the names
/// [`k_table_file`] gives them beside the page).
pub fn index_html(source: &str, labels: &[&str]) -> String {
    let mut rows = String::new();
    for k in labels {
        let file = |extension| k_table_file(Path::new(""), k, extension).display().to_string();
        let (jpg, png) = (file("jpg"), file("png"));
        let _ = writeln!(
            rows,
            "<tr><td>{k}</td><td><a href=\"{jpg}\"><img src=\"{jpg}\" alt=\"k = {k}, JPEG\"></a></td>\
             <td><a href=\"{png}\"><img src=\"{png}\" alt=\"k = {k}, PNG\"></a></td></tr>"
        );
    }
    let source = source.replace('&', "&amp;").replace('<', "&lt;");
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>spectone k-table</title>\n\
         <style>td{{padding:4px;text-align:center}} img{{max-width:256px}}</style></head>\n<body>\n\
         <h1>Tone mapping with k</h1>\n<p>Source: {source}. X₀ = kX/(1+kY), Y₀ = kY/(1+kY), Z₀ = kZ/(1+kY).</p>\n\
         <table>\n<tr><th>k</th><th>jpg</th><th>png</th></tr>\n{rows}</table>\n</body></html>\n"
    )
}

/// Tile edge in the contact sheet; larger images are shown nearest-neighbour downscaled.
const TILE: usize = 256;
const LABEL_HEIGHT: usize = 28;

/// All images side by side with their k labels; returns ((width, height), RGB8 pixels).
fn contact_sheet(images: &[(String, DisplayImage)]) -> Result<((usize, usize), Vec<u8>)> {
    use plotters::prelude::*;
    crate::core::font::register_plot_font()?;
    let tile = |img: &DisplayImage| {
        let scale = (img.width().max(img.height()) as f64 / TILE as f64).max(1.0);
        ((img.width() as f64 / scale) as usize, (img.height() as f64 / scale) as usize, scale)
    };
    let tile_h = images.iter().map(|(_, i)| tile(i).1).max().unwrap_or(1);
    let width: usize = images.iter().map(|(_, i)| tile(i).0 + 8).sum::<usize>() + 8;
    let height = tile_h + LABEL_HEIGHT + 16;
    let mut buffer = vec![255u8; width * height * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width as u32, height as u32)).into_drawing_area();
        let mut x = 8;
        for (label, img) in images {
            let (tw, th, scale) = tile(img);
            let rgb = img.to_rgb8(EXPORT_INVALID);
            let mut pixels = Vec::with_capacity(tw * th * 3);
            for r in 0..th {
                for c in 0..tw {
                    let (sr, sc) = ((r as f64 * scale) as usize, (c as f64 * scale) as usize);
                    let i = (sr.min(img.height() - 1) * img.width() + sc.min(img.width() - 1)) * 3;
                    pixels.extend_from_slice(&rgb[i..i + 3]);
                }
            }
            let style = TextStyle::from(("sans-serif", 18).into_font()).color(&BLACK);
            root.draw_text(&format!("k = {label}"), &style, (x as i32, 6))
                .map_err(|e| anyhow::anyhow!("drawing a label: {e}"))?;
            let area = root.clone().shrink((x as u32, LABEL_HEIGHT as u32 + 8), (tw as u32, th as u32));
            area.draw(
                &plotters::element::BitMapElement::with_owned_buffer((0, 0), (tw as u32, th as u32), pixels)
                    .ok_or_else(|| anyhow::anyhow!("tile size mismatch"))?,
            )
            .map_err(|e| anyhow::anyhow!("drawing a tile: {e}"))?;
            x += tw + 8;
        }
        root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(((width, height), buffer))
}
