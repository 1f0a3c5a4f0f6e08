//! Figures of runs and comparisons: which are drawn, and that they are real
//! images.

mod common;

use formation_report::data::RunData;
use formation_report::figures::{
    self, FigureError, Format, SvgFigure, comparison_svgs, draw_comparison, draw_run, run_svgs,
};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

const ALL: [&str; 10] = [
    "trajectories",
    "leader_tracking_errors",
    "leader_velocities",
    "estimates",
    "estimation_errors",
    "formation_errors",
    "speed_estimates",
    "speed_estimation_errors",
    "follower_velocities",
    "formation_error_total",
];

const COMPARISON: [&str; 4] = [
    "compare_formation_error_total",
    "compare_leader_velocities",
    "compare_follower_velocities",
    "compare_trajectories",
];

/// Figure height, px, by the number of panels.
fn height(stem: &str) -> u32 {
    match stem {
        "estimates" => 1200,
        "leader_tracking_errors"
        | "leader_velocities"
        | "estimation_errors"
        | "formation_errors"
        | "follower_velocities"
        | "compare_leader_velocities"
        | "compare_follower_velocities" => 1000,
        _ => 800,
    }
}

fn load(dir: &Path, preset: &str, duration: f64) -> RunData {
    RunData::load(&common::run_folder(dir, preset, duration)).unwrap()
}

/// The files `stems` in both formats, in the order `draw_run` returns them.
fn expected(dir: &Path, stems: &[&str]) -> Vec<PathBuf> {
    stems
        .iter()
        .flat_map(|s| ["png", "svg"].map(|e| dir.join(format!("{s}.{e}"))))
        .collect()
}

/// Every entry of `dir`, by name.
fn listing(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

/// Checks the folder holds exactly `files`, and no partial file.
fn assert_exactly(dir: &Path, files: &[PathBuf]) {
    let names = listing(dir);
    assert!(
        names.iter().all(|n| !n.contains(".partial")),
        "leftover partial files: {names:?}"
    );
    let wanted: BTreeSet<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, wanted);
}

/// Decodes a PNG and checks its size and that its plot area is not blank.
fn check_png(path: &Path, width: u32, height: u32) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(
        (info.width, info.height),
        (width, height),
        "{}",
        path.display()
    );
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("{}: unexpected colour type {other:?}", path.display()),
    };
    let (w, h) = (width as usize, height as usize);
    // Central region: the plot areas' middle; anything but white counts (grid
    // lines too).
    let pixel = |x: usize, y: usize| {
        let at = (y * w + x) * channels;
        [buf[at], buf[at + 1], buf[at + 2]]
    };
    let mut inked = 0;
    let mut total = 0;
    let mut colours = BTreeSet::new();
    for y in h / 4..3 * h / 4 {
        for x in w / 4..3 * w / 4 {
            let px = pixel(x, y);
            total += 1;
            if px.iter().any(|&c| c < 235) {
                inked += 1;
            }
            colours.insert(px);
        }
    }
    assert!(
        inked * 100 > total,
        "{}: only {inked} of {total} central pixels are inked",
        path.display()
    );
    // Text, axes and grid lines are grey: the curves are the coloured pixels
    // (more than the legend's samples alone).
    let coloured = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let px = pixel(x, y);
            px.iter().max().unwrap() - px.iter().min().unwrap() > 60
        })
        .count();
    assert!(
        coloured * 1000 > w * h,
        "{}: only {coloured} pixels are coloured",
        path.display()
    );
    assert!(
        colours.len() > 8,
        "{}: {} colours",
        path.display(),
        colours.len()
    );
}

/// The texts of an SVG, after checking it parses and draws lines.
fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let lines = doc
        .descendants()
        .filter(|n| matches!(n.tag_name().name(), "path" | "polyline" | "line"))
        .count();
    assert!(lines > 0, "no path, polyline or line element");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_owned())
        .collect()
}

/// Checks every PNG and SVG of `files` (stems from the file names): size, ink,
/// lines, and a text holding the title, which names the run.
fn check_files(files: &[PathBuf], titles: &[SvgFigure], run_name: &str) {
    for file in files {
        let stem = file.file_stem().unwrap().to_str().unwrap();
        match file.extension().unwrap().to_str().unwrap() {
            "png" => check_png(file, 1200, height(stem)),
            "svg" => {
                let texts = svg_texts(&std::fs::read_to_string(file).unwrap());
                let title = &titles.iter().find(|f| f.name == stem).unwrap().title;
                assert!(title.contains(run_name), "{title}");
                assert!(
                    texts.contains(title),
                    "{stem}: no text {title:?} in {texts:?}"
                );
            }
            other => panic!("unexpected file {other}"),
        }
    }
}

fn names(svgs: &[SvgFigure]) -> Vec<&str> {
    svgs.iter().map(|f| f.name.as_str()).collect()
}

#[test]
fn a_formation_run_has_all_ten_figures_in_both_formats() {
    let dir = common::scratch("figures-formation");
    let run = load(&dir, "paper-formation", 20.0);
    let out = dir.join("figures");
    let files = draw_run(&run, &out, &[Format::Png, Format::Svg]).unwrap();
    let wanted = expected(&out, &ALL);
    assert_eq!(files.len(), 20);
    assert_eq!(files, wanted);
    assert_exactly(&out, &wanted);
    let svgs = run_svgs(&run).unwrap();
    assert_eq!(names(&svgs), ALL);
    check_files(&files, &svgs, "paper-formation");
    // The in-memory SVG is the file's.
    for f in &svgs {
        assert_eq!(
            std::fs::read_to_string(out.join(format!("{}.svg", f.name))).unwrap(),
            f.svg
        );
    }
    // Drawing again replaces the files and leaves nothing else.
    let again = draw_run(&run, &out, &[Format::Svg, Format::Svg]).unwrap();
    assert_eq!(again.len(), 10);
    assert_exactly(&out, &wanted);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Draws `preset` shortened to `duration` s in `formats` and checks exactly
/// `stems` are drawn, in order, and are real images.
fn draws_exactly(scratch: &str, preset: &str, duration: f64, formats: &[Format], stems: &[&str]) {
    let dir = common::scratch(scratch);
    let run = load(&dir, preset, duration);
    let out = &dir.join("figures");
    let files = draw_run(&run, out, formats).unwrap();
    let wanted: Vec<PathBuf> = stems
        .iter()
        .flat_map(|s| {
            formats
                .iter()
                .map(move |f| out.join(format!("{s}.{}", f.extension())))
        })
        .collect();
    assert_eq!(files, wanted);
    assert_exactly(out, &wanted);
    let svgs = run_svgs(&run).unwrap();
    assert_eq!(names(&svgs), stems);
    check_files(&files, &svgs, preset);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_leader_only_run_has_only_the_leader_figures() {
    draws_exactly(
        "figures-leader",
        "paper-leader-tracking",
        20.0,
        &[Format::Png, Format::Svg],
        &[
            "trajectories",
            "leader_tracking_errors",
            "leader_velocities",
        ],
    );
}

#[test]
fn a_global_run_has_no_estimate_figures() {
    draws_exactly(
        "figures-global",
        "paper-comparison-global",
        15.0,
        &[Format::Png],
        &[
            "trajectories",
            "leader_tracking_errors",
            "leader_velocities",
            "formation_errors",
            "follower_velocities",
            "formation_error_total",
        ],
    );
}

#[test]
fn a_comparison_names_every_run_in_every_figure() {
    let dir = common::scratch("figures-comparison");
    let runs = [
        load(&dir, "paper-formation", 12.0),
        load(&dir, "paper-comparison-global", 12.0),
    ];
    let svgs = comparison_svgs(&runs).unwrap();
    assert_eq!(names(&svgs), COMPARISON);
    for f in &svgs {
        let texts = svg_texts(&f.svg);
        assert!(texts.contains(&f.title), "{}: no title", f.name);
        for run in &runs {
            // In the legend, not only in the title.
            let labels = texts
                .iter()
                .filter(|t| t.contains(&run.name) && **t != f.title);
            assert!(
                labels.count() > 0,
                "{}: {} not in the legend",
                f.name,
                run.name
            );
        }
    }
    let out = dir.join("compare");
    let files = draw_comparison(&runs, &out, &[Format::Png, Format::Svg]).unwrap();
    assert_eq!(files, expected(&out, &COMPARISON));
    assert_exactly(&out, &files);
    check_files(&files, &svgs, "paper-formation");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_comparison_of_leader_only_runs_skips_the_follower_figures() {
    let dir = common::scratch("figures-comparison-leaders");
    let a = load(&dir, "paper-leader-tracking", 10.0);
    let mut b = a.clone();
    b.name = "second".to_owned();
    let svgs = comparison_svgs(&[a, b]).unwrap();
    assert_eq!(
        names(&svgs),
        ["compare_leader_velocities", "compare_trajectories"]
    );
    assert!(comparison_svgs(&[]).unwrap().is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn empty_constant_and_non_finite_series_still_draw() {
    let dir = common::scratch("figures-degenerate");
    let mut run = load(&dir, "paper-formation", 5.0);
    // Constant, empty, all-zero and broken series; E over ten decades with
    // zeros (a logarithmic axis with clipping).
    run.leader_v.v.iter_mut().for_each(|v| *v = 0.5);
    run.reference_omega.v.iter_mut().for_each(|v| *v = 0.0);
    run.leader_omega.v.iter_mut().for_each(|v| *v = 0.0);
    run.estimate_x[0] = Default::default();
    run.estimation_speed_error = vec![Default::default(); 3];
    run.formation_error[1].v[3] = f64::NAN;
    run.formation_error[2].v[4] = f64::INFINITY;
    let count = run.total_error.v.len();
    for (k, v) in run.total_error.v.iter_mut().enumerate() {
        *v = if k % 7 == 0 {
            0.0
        } else {
            10f64.powf(-10.0 * k as f64 / count as f64)
        };
    }
    run.leader_path.x[2] = f64::NAN;
    let svgs = run_svgs(&run).unwrap();
    assert_eq!(names(&svgs), ALL);
    for f in &svgs {
        svg_texts(&f.svg);
    }
    let out = dir.join("figures");
    let files = draw_run(&run, &out, &[Format::Png]).unwrap();
    assert_eq!(files.len(), 10);
    check_png(&out.join("formation_error_total.png"), 1200, 800);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_unwritable_folder_is_an_io_error() {
    let dir = common::scratch("figures-unwritable");
    let run = load(&dir, "paper-leader-tracking", 5.0);
    let file = dir.join("not-a-folder");
    std::fs::write(&file, "").unwrap();
    let err = draw_run(&run, &file, &[Format::Svg]).unwrap_err();
    assert!(matches!(err, FigureError::Io { .. }), "{err}");
    assert!(err.to_string().contains("not-a-folder"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn formats_parse_and_name_their_extension() {
    assert_eq!(Format::parse("png"), Some(Format::Png));
    assert_eq!(Format::parse("SVG"), Some(Format::Svg));
    assert_eq!(Format::parse("jpg"), None);
    assert_eq!(Format::Png.extension(), "png");
    assert_eq!(Format::Svg.extension(), "svg");
}

/// Times the figures of the full paper-formation run (run with `--ignored`).
#[test]
#[ignore]
fn time_the_full_formation_figures() {
    let dir = common::scratch("figures-timing");
    let run = load(&dir, "paper-formation", 300.0);
    let out = dir.join("figures");
    let start = std::time::Instant::now();
    let files = figures::draw_run(&run, &out, &[Format::Png, Format::Svg]).unwrap();
    let both = start.elapsed();
    let start = std::time::Instant::now();
    let svgs = run_svgs(&run).unwrap();
    let svg = start.elapsed();
    println!(
        "draw_run, png+svg, {} files: {both:?}; run_svgs, {} figures: {svg:?}",
        files.len(),
        svgs.len()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
