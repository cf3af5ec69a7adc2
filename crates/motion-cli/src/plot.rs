//! `eval --plot FILE.png|FILE.svg`: what evo users look at, in one figure: on the left
//! each estimate's error against time with its rmse, median and mean, on the right the
//! trajectories from above (the ground truth grey, the aligned estimate coloured by its
//! error on viridis, with a colour bar).
//!
//! The figure is drawn by plotters; its text uses Ubuntu Light as egui's
//! `epaint_default_fonts` ships it (Ubuntu Font Licence 1.0, which allows embedding), so
//! that no system font is needed.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{Context, anyhow, bail};
use motion_args::EstimateReport;
use motion_core::Pose;
use motion_core::eval::{Scores, Stats};
use motion_core::nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::output;

/// The figure's size in pixels (SVG: user units).
pub const SIZE: (u32, u32) = (1200, 800);

/// The width of the colour bar's panel at the right edge, pixels.
pub const BAR_PANEL: u32 = 130;
/// The colour bar's width and its gap to the trajectory panel, pixels: the bar spans
/// x from `width - BAR_PANEL + BAR_GAP` to that + `BAR_WIDTH`.
pub const BAR_WIDTH: u32 = 25;
const BAR_GAP: u32 = 5;
/// Every chart's margin, pixels.
const MARGIN: u32 = 15;
/// The height of the x labels' area below each chart, pixels.
const X_LABELS: u32 = 50;
/// The width of the y labels' area left of each chart, pixels.
const Y_LABELS: u32 = 75;
/// The height of the trajectory panel's legend strip below its chart, pixels.
const LEGEND_STRIP: u32 = 30;

/// The font family the figure's text is drawn in (registered by [`register_font`]).
const FAMILY: &str = "sans-serif";

/// `--plot`'s file and the format its extension names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotFile {
    /// Where to write it.
    pub path: PathBuf,
    /// PNG or SVG.
    pub format: PlotFormat,
}

/// The formats `--plot` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotFormat {
    /// A PNG image.
    Png,
    /// An SVG drawing.
    Svg,
}

/// `--plot`'s value: a path ending in `.png` or `.svg` (any case).
pub fn parse_plot_file(s: &str) -> Result<PlotFile, String> {
    let path = PathBuf::from(s);
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let format = match ext.as_deref() {
        Some("png") => PlotFormat::Png,
        Some("svg") => PlotFormat::Svg,
        _ => {
            return Err(format!(
                "`{s}` ends in neither .png nor .svg: give e.g. eval.png or eval.svg"
            ));
        }
    };
    Ok(PlotFile { path, format })
}

/// What the figure says about the numbers: its title and the error's axis label with
/// its unit.
#[derive(Debug, Clone)]
pub struct Labels {
    /// `APE w.r.t. translation part, SE(3) Umeyama alignment`.
    pub title: String,
    /// `APE, translation part (m)`.
    pub error: String,
}

/// One estimate's curves.
#[derive(Debug, Clone)]
struct Series {
    name: String,
    /// `(x, error)`: seconds (or index, or metres along the ground truth) and the error.
    errors: Vec<(f64, f64)>,
    stats: Stats,
    /// The aligned estimate in the view's plane, and the error coloured at each point
    /// (`None` where no error starts there, e.g. KITTI's last poses).
    points: Vec<((f64, f64), Option<f64>)>,
}

/// Everything the figure draws, in its own coordinates.
#[derive(Debug, Clone)]
pub struct Figure {
    labels: Labels,
    x_label: String,
    /// Errors as points rather than a line (KITTI).
    scatter: bool,
    plane: [&'static str; 2],
    ground_truth: Vec<(f64, f64)>,
    series: Vec<Series>,
}

impl Figure {
    /// The figure of `reports` against the ground-truth poses `ground_truth`, seen from
    /// above along `up` (the axis the view looks down).
    ///
    /// # Errors
    /// When no estimate has an error to plot.
    pub fn new(
        labels: Labels,
        reports: &[EstimateReport],
        ground_truth: &[Pose],
        up: Vector3<f64>,
    ) -> anyhow::Result<Self> {
        let view = View::looking_down(up);
        let kitti = reports
            .iter()
            .any(|r| matches!(r.score.scores, Scores::Kitti(_)));
        let timed = reports.iter().all(|r| r.times.is_some());
        let x_label = match (kitti, timed) {
            (true, _) => "start of the segment along the ground truth's path (m)",
            (false, true) => "time from the first scored pose (s)",
            (false, false) => "estimate pose index",
        };
        let series = reports
            .iter()
            .map(|r| series(r, &view, timed))
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(Self {
            labels,
            x_label: x_label.to_string(),
            scatter: kitti,
            plane: view.names,
            ground_truth: ground_truth
                .iter()
                .map(|p| view.project(p.translation()))
                .collect(),
            series,
        })
    }

    /// The figure as `format`'s bytes.
    ///
    /// # Errors
    /// When plotters cannot draw it or the PNG cannot be encoded.
    pub fn render(&self, format: PlotFormat) -> anyhow::Result<Vec<u8>> {
        register_font()?;
        let (w, h) = SIZE;
        match format {
            PlotFormat::Png => {
                let mut rgb = vec![0u8; w as usize * h as usize * 3];
                {
                    let root = BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area();
                    self.draw(&root)
                        .map_err(|e| anyhow!("drawing the plot: {e}"))?;
                    root.present()
                        .map_err(|e| anyhow!("drawing the plot: {e}"))?;
                }
                let mut png = Vec::new();
                let encoder = image::codecs::png::PngEncoder::new_with_quality(
                    &mut png,
                    image::codecs::png::CompressionType::Best,
                    image::codecs::png::FilterType::Adaptive,
                );
                image::ImageEncoder::write_image(
                    encoder,
                    &rgb,
                    w,
                    h,
                    image::ExtendedColorType::Rgb8,
                )
                .context("encoding the plot as PNG")?;
                Ok(png)
            }
            PlotFormat::Svg => {
                let mut svg = String::new();
                {
                    let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
                    self.draw(&root)
                        .map_err(|e| anyhow!("drawing the plot: {e}"))?;
                    root.present()
                        .map_err(|e| anyhow!("drawing the plot: {e}"))?;
                }
                Ok(svg.into_bytes())
            }
        }
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let body = root.titled(&self.labels.title, (FAMILY, 24).into_font())?;
        let (w, _) = body.dim_in_pixel();
        let (left, right) = body.split_horizontally(w * 47 / 100);
        let (view, bar) = right.split_horizontally(right.dim_in_pixel().0 - BAR_PANEL);
        self.draw_errors(&left)?;
        let range = self.colour_range();
        self.draw_trajectories(&view, range)?;
        draw_colour_bar(&bar, range, &self.labels.error)
    }

    /// The left panel: error against time, rmse, median and mean.
    fn draw_errors<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let all = || self.series.iter().flat_map(|s| s.errors.iter());
        let x = padded(span(all().map(|e| e.0)), 0.0);
        let y_max = all().map(|e| e.1).fold(0.0, f64::max);
        // room above the data for the legend: one row per series and per line
        let rows = self.series.len() * 4;
        let plot_h = area.dim_in_pixel().1.saturating_sub(2 * MARGIN + X_LABELS) as f64;
        let legend_px = (rows as f64 * 22.0 + 20.0).min(0.7 * plot_h);
        let top = match y_max > 0.0 {
            true => y_max * 1.02 / (1.0 - legend_px / plot_h),
            false => 1.0,
        };
        let mut chart = ChartBuilder::on(area)
            .margin(MARGIN)
            .x_label_area_size(X_LABELS)
            .y_label_area_size(Y_LABELS)
            .build_cartesian_2d(x.0..x.1, 0.0..top)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.labels.error)
            .label_style((FAMILY, 15))
            .axis_desc_style((FAMILY, 17))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        let one = self.series.len() == 1;
        for (i, s) in self.series.iter().enumerate() {
            let colour = match one {
                true => RGBColor(70, 90, 140),
                false => {
                    let (r, g, b) = Palette99::pick(i).rgb();
                    RGBColor(r, g, b)
                }
            };
            let errors = s.errors.iter().copied();
            let name = match one {
                true if self.scatter => "segments".to_string(),
                true => "error".to_string(),
                false => s.name.clone(),
            };
            // KITTI's segments of several lengths start at each frame: points, not a line
            let drawn = match self.scatter {
                true => chart
                    .draw_series(errors.map(|e| Circle::new(e, 2, colour.mix(0.6).filled())))?,
                false => chart.draw_series(LineSeries::new(errors, colour.stroke_width(1)))?,
            };
            drawn.label(name).legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
            });
            let lines = [
                ("rmse", s.stats.rmse, RGBColor(200, 30, 30)),
                ("median", s.stats.median, RGBColor(30, 150, 60)),
                ("mean", s.stats.mean, RGBColor(230, 140, 0)),
            ];
            for (label, value, line_colour) in lines {
                let line_colour = if one { line_colour } else { colour };
                let text = match one {
                    true => format!("{label} {}", number(value)),
                    false => format!("{}: {label} {}", s.name, number(value)),
                };
                let style = line_colour.stroke_width(2);
                let ends = [(x.0, value), (x.1, value)];
                // rmse solid, median dashed, mean dotted, in the legend too: lines that lie
                // close stay apart
                let dash = move |(x, y): (i32, i32), pieces: [(i32, i32); 3]| {
                    let [a, b, c] = pieces
                        .map(|(from, to)| PathElement::new([(x + from, y), (x + to, y)], style));
                    EmptyElement::at((0, 0)) + a + b + c
                };
                match label {
                    "median" => chart
                        .draw_series(DashedLineSeries::new(ends, 10, 6, style))?
                        .label(text)
                        .legend(move |p| dash(p, [(0, 6), (9, 14), (17, 20)])),
                    "mean" => chart
                        .draw_series(DashedLineSeries::new(ends, 3, 4, style))?
                        .label(text)
                        .legend(move |p| dash(p, [(0, 3), (8, 11), (16, 19)])),
                    _ => chart
                        .draw_series(LineSeries::new(ends, style))?
                        .label(text)
                        .legend(move |p| dash(p, [(0, 7), (7, 14), (14, 20)])),
                };
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FAMILY, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
    }

    /// The smallest and largest error coloured on the trajectories.
    fn colour_range(&self) -> (f64, f64) {
        let values = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter_map(|p| p.1));
        let (lo, hi) = span(values);
        match hi > lo {
            true => (lo, hi),
            // one value (or none): a bar of some width around it
            false => (lo, lo + lo.abs().max(1e-9)),
        }
    }

    /// The right panel: ground truth and aligned estimates from above, at equal scales.
    fn draw_trajectories<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        colours: (f64, f64),
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let (chart_area, legend) = area.split_vertically(area.dim_in_pixel().1 - LEGEND_STRIP);
        let points = || {
            self.ground_truth.iter().copied().chain(
                self.series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.0)),
            )
        };
        let (x, y) = (span(points().map(|p| p.0)), span(points().map(|p| p.1)));
        let builder = || {
            let mut b = ChartBuilder::on(&chart_area);
            b.margin(MARGIN)
                .x_label_area_size(X_LABELS)
                .y_label_area_size(Y_LABELS);
            b
        };
        // the plotting area's pixels, from a chart drawn nothing on
        let pixels = builder()
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)?
            .plotting_area()
            .dim_in_pixel();
        let (x, y) = equal_scale(padded(x, 0.05), padded(y, 0.05), pixels);
        let mut chart = builder().build_cartesian_2d(x.0..x.1, y.0..y.1)?;
        chart
            .configure_mesh()
            .x_labels(7)
            .x_desc(format!("{} (m)", self.plane[0]))
            .y_desc(format!("{} (m)", self.plane[1]))
            .label_style((FAMILY, 15))
            .axis_desc_style((FAMILY, 17))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        let grey = RGBColor(150, 150, 150);
        chart.draw_series(LineSeries::new(
            self.ground_truth.iter().copied(),
            grey.stroke_width(2),
        ))?;
        for s in &self.series {
            chart.draw_series(LineSeries::new(
                s.points.iter().map(|p| p.0),
                RGBColor(60, 60, 60).mix(0.5).stroke_width(1),
            ))?;
            chart.draw_series(s.points.iter().filter_map(|&(p, e)| {
                e.map(|e| Circle::new(p, 2, viridis(e, colours).filled()))
            }))?;
        }
        // the legend below the chart, where it covers nothing
        let font = (FAMILY, 15).into_font();
        let (x0, y0) = (MARGIN as i32 + Y_LABELS as i32, 10);
        legend.draw(&PathElement::new(
            [(x0, y0), (x0 + 25, y0)],
            grey.stroke_width(2),
        ))?;
        legend.draw(&Text::new("ground truth", (x0 + 32, y0 - 8), font.clone()))?;
        let x1 = x0 + 170;
        for (k, e) in [0.1, 0.5, 0.9].into_iter().enumerate() {
            let c = viridis(colours.0 + e * (colours.1 - colours.0), colours);
            legend.draw(&Circle::new((x1 + 8 * k as i32, y0), 3, c.filled()))?;
        }
        let text = match self.series.len() {
            1 => "aligned estimate, coloured by its error".to_string(),
            n => format!("{n} aligned estimates, coloured by their errors"),
        };
        legend.draw(&Text::new(text, (x1 + 30, y0 - 8), font))?;
        Ok(())
    }
}

/// The colour bar: viridis from the smallest to the largest error, labelled with the
/// error and its unit.
fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    range: (f64, f64),
    label: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (area, _) = area.split_vertically(area.dim_in_pixel().1 - LEGEND_STRIP);
    // the labels right of the bar, where they have room
    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .margin_left(BAR_GAP)
        .x_label_area_size(X_LABELS)
        .right_y_label_area_size(BAR_PANEL - BAR_GAP - BAR_WIDTH - MARGIN)
        .build_cartesian_2d(0.0..1.0, range.0..range.1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .set_all_tick_mark_size(5)
        .y_desc(label)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()?;
    const STEPS: usize = 256;
    let step = (range.1 - range.0) / STEPS as f64;
    chart.draw_series((0..STEPS).map(|k| {
        let v = range.0 + k as f64 * step;
        Rectangle::new(
            [(0.0, v), (1.0, v + step)],
            viridis(v + 0.5 * step, range).filled(),
        )
    }))?;
    Ok(())
}

/// `value`'s colour on viridis over `range` (clamped at its ends).
pub fn viridis(value: f64, range: (f64, f64)) -> RGBColor {
    let t = match range.1 > range.0 {
        true => ((value - range.0) / (range.1 - range.0)).clamp(0.0, 1.0),
        false => 0.0,
    };
    ViridisRGB.get_color(t as f32)
}

/// The smallest and largest of `values` that are finite, `(0, 1)` for none.
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    match lo <= hi {
        true => (lo, hi),
        false => (0.0, 1.0),
    }
}

/// `range` widened by `fraction` of its length on each side; a range of one value
/// becomes one of length 1 (or of its magnitude) around it.
fn padded(range: (f64, f64), fraction: f64) -> (f64, f64) {
    let length = range.1 - range.0;
    match length > 0.0 {
        true => (range.0 - fraction * length, range.1 + fraction * length),
        false => {
            let half = 0.5 * range.0.abs().max(1.0);
            (range.0 - half, range.1 + half)
        }
    }
}

/// The ranges `x` and `y` widened about their centres so that one unit is as many
/// pixels along x as along y in a plotting area of `pixels` (width, height): the
/// trajectories keep their shape.
pub fn equal_scale(x: (f64, f64), y: (f64, f64), pixels: (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (f64::from(pixels.0.max(1)), f64::from(pixels.1.max(1)));
    // units per pixel: the larger of the two, so that both ranges fit
    let per_pixel = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
    let around = |r: (f64, f64), px: f64| {
        let centre = 0.5 * (r.0 + r.1);
        (centre - 0.5 * per_pixel * px, centre + 0.5 * per_pixel * px)
    };
    (around(x, w), around(y, h))
}

/// How the view from above maps a position to the figure's plane.
struct View {
    /// The axes drawn right and up.
    axes: [usize; 2],
    names: [&'static str; 2],
}

impl View {
    /// Looking down `up` (its largest component decides the axis): the two other axes,
    /// ordered so that right x up = `up` (seen from above, not mirrored).
    fn looking_down(up: Vector3<f64>) -> Self {
        let k = up.iamax();
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let axes = match up[k] >= 0.0 {
            true => [a, b],
            false => [b, a],
        };
        const NAMES: [&str; 3] = ["x", "y", "z"];
        Self {
            axes,
            names: [NAMES[axes[0]], NAMES[axes[1]]],
        }
    }

    fn project(&self, p: &Vector3<f64>) -> (f64, f64) {
        (p[self.axes[0]], p[self.axes[1]])
    }
}

/// One estimate's errors against x, their statistics, and its points coloured.
fn series(r: &EstimateReport, view: &View, timed: bool) -> anyhow::Result<Series> {
    let seconds = r.times.as_ref().filter(|_| timed).map(|t| t.to_seconds());
    // x of the k-th associated pose: seconds from the first scored one, else its index
    let at = |k: usize| match &seconds {
        Some(s) => s[r.indices[k]] - s[r.indices[0]],
        None => r.indices[k] as f64,
    };
    let mut at_point: Vec<Vec<f64>> = vec![Vec::new(); r.indices.len()];
    let errors: Vec<(f64, f64)> = match &r.score.scores {
        Scores::Errors { errors, pairs, .. } => errors
            .iter()
            .enumerate()
            .map(|(n, &e)| {
                // RPE: the pair's first pose
                let k = pairs.as_ref().map_or(n, |p| p[n].0);
                at_point[k].push(e);
                (at(k), e)
            })
            .collect(),
        Scores::Kitti(drift) => {
            let along = path_distances(&r.ground_truth);
            drift
                .all
                .iter()
                .map(|s| {
                    let e = 100.0 * s.translation;
                    at_point[s.first].push(e);
                    (along[s.first], e)
                })
                .collect()
        }
    };
    let values: Vec<f64> = errors.iter().map(|e| e.1).collect();
    let stats = Stats::new(&values)
        .ok_or_else(|| anyhow!("--plot: {}: there is no error to plot", r.name))?;
    let points = r
        .score
        .aligned
        .iter()
        .zip(at_point)
        .map(|(p, e)| {
            let mean = (!e.is_empty()).then(|| e.iter().sum::<f64>() / e.len() as f64);
            (view.project(p.translation()), mean)
        })
        .collect();
    let mut errors = errors;
    errors.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(Series {
        name: r.name.clone(),
        errors,
        stats,
        points,
    })
}

/// The distance along `poses`' positions from the first to each.
fn path_distances(poses: &[Pose]) -> Vec<f64> {
    let mut along = 0.0;
    let mut out = Vec::with_capacity(poses.len());
    for (k, p) in poses.iter().enumerate() {
        if k > 0 {
            along += (p.translation() - poses[k - 1].translation()).norm();
        }
        out.push(along);
    }
    out
}

/// A legend's number: 4 significant digits.
fn number(v: f64) -> String {
    match v.abs() {
        0.0 => "0".to_string(),
        a if (1e-3..1e4).contains(&a) => {
            let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
            format!("{v:.decimals$}")
        }
        _ => format!("{v:.3e}"),
    }
}

/// Registers the embedded font once for plotters.
fn register_font() -> anyhow::Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(
            FAMILY,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        )
        .is_ok()
    });
    match ok {
        true => Ok(()),
        false => bail!("--plot: the built-in font cannot be read"),
    }
}

/// The plot written to a temporary file beside `path`, to be renamed into place by
/// [`Staged::persist`] once everything else is written: an error before then leaves no
/// plot, and a directory that cannot be written is found before any other output.
#[derive(Debug)]
pub struct Staged {
    temp: tempfile::NamedTempFile,
    path: PathBuf,
}

/// Writes `bytes` to a temporary file in `path`'s directory, with the permissions an
/// existing `path` has (else the default for a new file).
///
/// # Errors
/// When `path` is a directory or its directory cannot be written, naming `--plot` and
/// the path.
pub fn stage(path: &Path, bytes: &[u8]) -> anyhow::Result<Staged> {
    let name = path.display();
    let existing = match fs::metadata(path) {
        Ok(meta) => Some(meta),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(e).with_context(|| format!("--plot {name}: cannot write there")),
    };
    if existing.as_ref().is_some_and(|m| !m.is_file()) {
        bail!("--plot {name}: not a regular file; give a file name ending in .png or .svg");
    }
    let dir = output::parent_dir(path);
    let mut temp = output::temp_in(dir, existing.as_ref(), ".plot.").map_err(|e| {
        // the reason, without tempfile's random name
        let why = match fs::metadata(dir) {
            Err(missing) => missing.to_string(),
            Ok(m) if !m.is_dir() => "not a directory".to_string(),
            Ok(_) => e.kind().to_string(),
        };
        anyhow!(
            "--plot {name}: cannot create a file in {}: {why}",
            dir.display()
        )
    })?;
    temp.write_all(bytes)
        .and_then(|()| temp.as_file().sync_all())
        .with_context(|| format!("--plot {name}"))?;
    Ok(Staged {
        temp,
        path: path.to_path_buf(),
    })
}

impl Staged {
    /// Renames the plot into place.
    ///
    /// # Errors
    /// When the rename fails.
    pub fn persist(self) -> anyhow::Result<()> {
        let name = self.path.display().to_string();
        self.temp
            .persist(&self.path)
            .map_err(|e| e.error)
            .with_context(|| format!("--plot {name}: cannot replace the file"))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_runs_from_dark_purple_to_yellow_and_clamps() {
        let (lo, hi) = (viridis(2.0, (2.0, 4.0)), viridis(4.0, (2.0, 4.0)));
        // viridis' ends: #440154 and #fde725
        assert!(lo.0 < 80 && lo.1 < 10 && lo.2 > 70, "{lo:?}");
        assert!(hi.0 > 240 && hi.1 > 220 && hi.2 < 50, "{hi:?}");
        assert_eq!(viridis(-1.0, (2.0, 4.0)), lo);
        assert_eq!(viridis(9.0, (2.0, 4.0)), hi);
        let mid = viridis(3.0, (2.0, 4.0));
        assert!(
            mid != lo && mid != hi && mid.1 > lo.1 && mid.1 < hi.1,
            "{mid:?}"
        );
    }

    #[test]
    fn equal_scale_gives_both_axes_the_same_units_per_pixel_and_keeps_the_data() {
        let (x, y) = equal_scale((0.0, 10.0), (-1.0, 1.0), (600, 400));
        let per_x = (x.1 - x.0) / 600.0;
        let per_y = (y.1 - y.0) / 400.0;
        assert!((per_x - per_y).abs() < 1e-12, "{per_x} {per_y}");
        assert_eq!(x, (0.0, 10.0), "the wide range decides the scale");
        assert!(y.0 < -1.0 && y.1 > 1.0 && (y.0 + y.1).abs() < 1e-12);
        let (x, y) = equal_scale((0.0, 1.0), (0.0, 8.0), (600, 400));
        assert_eq!(y, (0.0, 8.0));
        assert!(((x.1 - x.0) / 600.0 - 8.0 / 400.0).abs() < 1e-12);
    }

    #[test]
    fn the_view_from_above_is_not_mirrored() {
        for (up, names) in [
            (Vector3::z(), ["x", "y"]),
            (-Vector3::z(), ["y", "x"]),
            (Vector3::y(), ["z", "x"]),
            (-Vector3::y(), ["x", "z"]),
        ] {
            let v = View::looking_down(up);
            assert_eq!(v.names, names);
            let (mut right, mut upward) = (Vector3::zeros(), Vector3::zeros());
            right[v.axes[0]] = 1.0;
            upward[v.axes[1]] = 1.0;
            assert_eq!(right.cross(&upward), up);
        }
    }

    #[test]
    fn plot_files_are_png_or_svg_by_extension() {
        assert_eq!(parse_plot_file("a/b.PNG").unwrap().format, PlotFormat::Png);
        assert_eq!(parse_plot_file("b.svg").unwrap().format, PlotFormat::Svg);
        for bad in ["b.jpg", "b", "-"] {
            let e = parse_plot_file(bad).unwrap_err();
            assert!(e.contains(".png nor .svg"), "{e}");
        }
    }

    #[test]
    fn padding_and_numbers() {
        assert_eq!(padded((1.0, 3.0), 0.5), (0.0, 4.0));
        assert_eq!(padded((2.0, 2.0), 0.1), (1.0, 3.0));
        assert_eq!(span([3.0, f64::NAN, -1.0].into_iter()), (-1.0, 3.0));
        assert_eq!(number(0.012346), "0.01235");
        assert_eq!(number(123.456), "123.5");
        assert_eq!(number(2.5e-5), "2.500e-5");
    }
}
