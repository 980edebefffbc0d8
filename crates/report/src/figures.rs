//! The six figures, drawn with `plotters` into in-memory SVG strings.
//!
//! Every function checks its data first (lengths, finiteness) and returns a [`ReportError`]
//! naming the figure; drawing into a `String` cannot fail on I/O, so a drawing error would be
//! a bug in the plotting library.

use std::error::Error;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::{AmiCurve, Confusion, FaultRegion, HeatMap, LocusData, Series, TimeSeries};
use super::ellipse::axis_ratio;
use super::ReportError;

/// One figure as an SVG document (a `<svg>` root element, UTF-8), made by the renderers of
/// this module only, so that the page builder can inline it without re-checking it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Svg(String);

impl Svg {
    /// A figure drawn by another renderer of this crate (well-formed, text escaped).
    pub(crate) fn from_renderer(text: String) -> Self {
        Self(text)
    }

    /// The SVG text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

/// The locus figure with the numbers written on it.
#[derive(Debug, Clone, PartialEq)]
pub struct LocusFigure {
    /// The figure.
    pub svg: Svg,
    /// Axis ratio (≥ 1) of the log's locus by PCA, from all the points given.
    pub axis_ratio: f64,
    /// The same for the healthy twin reference, when one was given.
    pub reference_axis_ratio: Option<f64>,
}

/// The log's colour (blue).
const LOG_COLOUR: RGBColor = RGBColor(31, 119, 180);
/// The healthy twin reference's colour (orange).
const REFERENCE_COLOUR: RGBColor = RGBColor(230, 120, 20);
/// Phase a, b, c (red, green, purple: distinct in print and for most colour blindness).
const PHASE_COLOURS: [RGBColor; 3] = [
    RGBColor(200, 40, 40),
    RGBColor(30, 140, 60),
    RGBColor(90, 60, 170),
];
/// The fault-region marker (dark red).
const REGION_COLOUR: RGBColor = RGBColor(170, 20, 60);
const FONT: &str = "sans-serif";
const CAPTION_PX: u32 = 24;
const AXIS_TITLE_PX: u32 = 19;
const TICK_PX: u32 = 16;
const LEGEND_PX: u32 = 16;
/// At most this many points per drawn curve: enough for a 900 px wide figure.
const MAX_LINE_POINTS: usize = 3000;
/// At most this many points of a locus (stride-thinned; the ratio uses all of them).
const MAX_LOCUS_POINTS: usize = 4000;

type DrawResult = Result<(), Box<dyn Error>>;
type Root<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type LineChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The mesh of every line figure: axis titles, tick labels with the given decimals, a light
/// grid without minor lines.
fn line_mesh(
    chart: &mut LineChart<'_, '_>,
    x_desc: &str,
    y_desc: &str,
    x_decimals: usize,
    y_decimals: usize,
) -> DrawResult {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .axis_desc_style(axis_title_style())
        .label_style(tick_style())
        .x_label_formatter(&|v| format!("{v:.x_decimals$}"))
        .y_label_formatter(&|v| format!("{v:.y_decimals$}"))
        .max_light_lines(0)
        .bold_line_style(BLACK.mix(0.1))
        .draw()?;
    Ok(())
}

/// Draws into an in-memory SVG of `size` pixels with a white background.
fn render(
    what: &'static str,
    size: (u32, u32),
    draw: impl FnOnce(&Root<'_>) -> DrawResult,
) -> Result<Svg, ReportError> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        let drawn = root
            .fill(&WHITE)
            .map_err(Box::<dyn Error>::from)
            .and_then(|()| draw(&root))
            .and_then(|()| root.present().map_err(Box::<dyn Error>::from));
        drawn.map_err(|e| ReportError::Draw {
            what,
            message: e.to_string(),
        })?;
    }
    Ok(Svg(buf))
}

fn caption_style() -> TextStyle<'static> {
    (FONT, CAPTION_PX).into_font().style(FontStyle::Bold).into()
}

fn axis_title_style() -> TextStyle<'static> {
    (FONT, AXIS_TITLE_PX).into_font().color(&BLACK)
}

fn tick_style() -> TextStyle<'static> {
    (FONT, TICK_PX).into_font().color(&BLACK)
}

fn legend_style() -> TextStyle<'static> {
    (FONT, LEGEND_PX).into_font().color(&BLACK)
}

fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), ReportError> {
    if expected == found {
        Ok(())
    } else {
        Err(ReportError::LengthMismatch {
            what,
            expected,
            found,
        })
    }
}

fn check_finite(what: &'static str, values: &[f64]) -> Result<(), ReportError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(ReportError::NonFinite { what, index }),
        None => Ok(()),
    }
}

fn check_increasing(what: &'static str, values: &[f64]) -> Result<(), ReportError> {
    match values.windows(2).position(|w| w[1] < w[0]) {
        Some(i) => Err(ReportError::NotIncreasing { what, index: i + 1 }),
        None => Ok(()),
    }
}

/// Every row of a table holds `width` cells.
fn check_rows<T>(what: &'static str, rows: &[Vec<T>], width: usize) -> Result<(), ReportError> {
    match rows.iter().position(|r| r.len() != width) {
        None => Ok(()),
        Some(row) => Err(ReportError::RaggedRow {
            what,
            row,
            expected: width,
            found: rows[row].len(),
        }),
    }
}

fn check_min_points(what: &'static str, needed: usize, found: usize) -> Result<(), ReportError> {
    if found < needed {
        Err(ReportError::TooFewPoints {
            what,
            needed,
            found,
        })
    } else {
        Ok(())
    }
}

/// Finite `(min, max)` of some slices (all already checked finite and not all empty).
fn bounds<'a>(slices: impl IntoIterator<Item = &'a [f64]>) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in slices.into_iter().flatten() {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    if lo > hi {
        (0.0, 1.0)
    } else {
        (lo, hi)
    }
}

/// `(lo, hi)` widened by `below` and `above` times its span; a zero span becomes ±1 % of the
/// value (or ±1 at zero), so a flat line still gets an axis.
fn padded((lo, hi): (f64, f64), below: f64, above: f64) -> std::ops::Range<f64> {
    let span = hi - lo;
    if span <= 0.0 {
        let half = if lo == 0.0 { 1.0 } else { 0.01 * lo.abs() };
        return (lo - half)..(hi + half);
    }
    (lo - below * span)..(hi + above * span)
}

/// Thins `(t[i], y[i])` to at most `max_points` points (at least 4 are kept when there are
/// that many) by min/max decimation: the samples are cut into `max_points / 2` consecutive
/// buckets and each bucket keeps its smallest and its largest value, in time order. Peaks,
/// troughs and the envelope of a ripple survive, which plain striding would alias away.
/// Shorter input is returned unchanged. `t` and `y` must have the same length (extra
/// elements of the longer one are ignored).
pub fn decimate_min_max(t: &[f64], y: &[f64], max_points: usize) -> (Vec<f64>, Vec<f64>) {
    let n = t.len().min(y.len());
    let max_points = max_points.max(4);
    if n <= max_points {
        return (t[..n].to_vec(), y[..n].to_vec());
    }
    let buckets = max_points / 2;
    let size = n.div_ceil(buckets);
    let mut out_t = Vec::with_capacity(2 * buckets);
    let mut out_y = Vec::with_capacity(2 * buckets);
    for start in (0..n).step_by(size) {
        let end = (start + size).min(n);
        let (mut i_min, mut i_max) = (start, start);
        for i in start..end {
            if y[i] < y[i_min] {
                i_min = i;
            }
            if y[i] > y[i_max] {
                i_max = i;
            }
        }
        let (first, second) = if i_min <= i_max {
            (i_min, i_max)
        } else {
            (i_max, i_min)
        };
        out_t.push(t[first]);
        out_y.push(y[first]);
        if second != first {
            out_t.push(t[second]);
            out_y.push(y[second]);
        }
    }
    (out_t, out_y)
}

/// Legend box in the upper right, white and framed.
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.6))
        .label_font(legend_style())
        .margin(10)
        .draw()
        .map_err(|e| Box::<dyn Error>::from(e.to_string()))
}

/// Legend swatch: a short thick line in the series' colour.
fn swatch(colour: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], colour.stroke_width(3))
}

/// Figure 1: the three phase currents \[A\] over time \[ms\], titled `title`. Pass a short
/// excerpt (a few supply periods, see [`Series::excerpt`]); longer series are thinned by
/// [`decimate_min_max`]. `y_limits_amp` optionally gives current-axis limits `(low, high)`
/// \[A\] (padded as usual), so that a log and its reference drawn side by side share one
/// scale; limits that do not hold the data are widened to hold it.
///
/// # Errors
/// Mismatched lengths, fewer than 2 samples, a non-finite value or limit.
pub fn phase_currents_titled_svg(
    series: &Series,
    title: &str,
    y_limits_amp: Option<(f64, f64)>,
) -> Result<Svg, ReportError> {
    const WHAT: &str = "phase currents figure";
    let n = series.t_s.len();
    check_min_points(WHAT, 2, n)?;
    for v in [&series.ia_amp, &series.ib_amp, &series.ic_amp] {
        check_len(WHAT, n, v.len())?;
        check_finite(WHAT, v)?;
    }
    check_finite(WHAT, &series.t_s)?;
    check_increasing(WHAT, &series.t_s)?;
    let t_ms: Vec<f64> = series.t_s.iter().map(|t| t * 1e3).collect();
    let phases = [
        ("i_a", &series.ia_amp),
        ("i_b", &series.ib_amp),
        ("i_c", &series.ic_amp),
    ];
    let x_range = padded(bounds([t_ms.as_slice()]), 0.0, 0.0);
    // Headroom on top for the legend.
    let (mut y_lo, mut y_hi) = bounds(phases.iter().map(|(_, v)| v.as_slice()));
    if let Some((lo, hi)) = y_limits_amp {
        check_finite(WHAT, &[lo, hi])?;
        (y_lo, y_hi) = (y_lo.min(lo.min(hi)), y_hi.max(lo.max(hi)));
    }
    let y_range = padded((y_lo, y_hi), 0.06, 0.30);
    let (x_decimals, y_decimals) = (tick_decimals(&x_range), tick_decimals(&y_range));
    render(WHAT, (960, 440), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, caption_style())
            .margin(14)
            .x_label_area_size(52)
            .y_label_area_size(72)
            .build_cartesian_2d(x_range, y_range)?;
        line_mesh(
            &mut chart,
            "time [ms]",
            "phase current [A]",
            x_decimals,
            y_decimals,
        )?;
        for ((name, values), colour) in phases.iter().zip(PHASE_COLOURS) {
            let (t, y) = decimate_min_max(&t_ms, values, MAX_LINE_POINTS);
            chart
                .draw_series(LineSeries::new(
                    t.into_iter().zip(y),
                    colour.stroke_width(2),
                ))?
                .label(*name)
                .legend(swatch(colour));
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}

/// Checks a locus and returns it thinned for drawing, with its axis ratio.
fn prepare_locus(
    what: &'static str,
    locus: &LocusData,
) -> Result<(Vec<(f64, f64)>, f64), ReportError> {
    check_len(what, locus.id_amp.len(), locus.iq_amp.len())?;
    let ratio = axis_ratio(&locus.id_amp, &locus.iq_amp).map_err(|e| match e {
        ReportError::LengthMismatch {
            expected, found, ..
        } => ReportError::LengthMismatch {
            what,
            expected,
            found,
        },
        ReportError::TooFewPoints { needed, found, .. } => ReportError::TooFewPoints {
            what,
            needed,
            found,
        },
        ReportError::NonFinite { index, .. } => ReportError::NonFinite { what, index },
        ReportError::DegenerateLocus { .. } => ReportError::DegenerateLocus { what },
        other => other,
    })?;
    let n = locus.id_amp.len();
    let stride = n.div_ceil(MAX_LOCUS_POINTS).max(1);
    let points = (0..n)
        .step_by(stride)
        .map(|i| (locus.id_amp[i], locus.iq_amp[i]))
        .collect();
    Ok((points, ratio))
}

/// Ranges of equal scale (units per pixel) on both axes for a plotting area of
/// `pixels = (width, height)`, centred on the data's bounding box and covering it with a
/// margin of `pad` times the larger span on every side.
fn equal_aspect_ranges(
    (x_lo, x_hi): (f64, f64),
    (y_lo, y_hi): (f64, f64),
    pixels: (u32, u32),
    pad: f64,
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let (w, h) = (f64::from(pixels.0.max(1)), f64::from(pixels.1.max(1)));
    let span = (x_hi - x_lo).max(y_hi - y_lo).max(1e-9) * (1.0 + 2.0 * pad);
    // Units per pixel: the larger of what each axis needs.
    let scale = (span / w).max(span / h);
    let (cx, cy) = (0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi));
    let (hx, hy) = (0.5 * scale * w, 0.5 * scale * h);
    ((cx - hx)..(cx + hx), (cy - hy)..(cy + hy))
}

/// Figure 2: the Park's vector locus, `I_q` over `I_d` \[A\], equal aspect (one ampere is as
/// long on both axes, so a circle looks round), with the optional healthy twin reference
/// overlaid. The fitted ellipse's axis ratio (PCA, see [`axis_ratio`]) of each locus is
/// written in the legend and returned.
///
/// # Errors
/// Mismatched lengths, fewer than 3 points, a non-finite value, or a degenerate locus, in
/// the log or in the reference.
pub fn locus_svg(
    log: &LocusData,
    reference: Option<&LocusData>,
) -> Result<LocusFigure, ReportError> {
    const WHAT: &str = "Park's vector locus figure";
    const WHAT_REF: &str = "Park's vector locus figure (reference)";
    let (log_points, ratio) = prepare_locus(WHAT, log)?;
    let reference_in = reference;
    let reference = reference_in
        .map(|r| prepare_locus(WHAT_REF, r))
        .transpose()?;
    let mut x_slices = vec![log.id_amp.as_slice()];
    let mut y_slices = vec![log.iq_amp.as_slice()];
    if let Some(r) = reference_in {
        x_slices.push(r.id_amp.as_slice());
        y_slices.push(r.iq_amp.as_slice());
    }
    let x_bounds = bounds(x_slices);
    let y_bounds = bounds(y_slices);
    let reference_ratio = reference.as_ref().map(|(_, r)| *r);
    let svg = render(WHAT, (760, 820), |root| {
        let titled = root.titled("Park's vector locus", caption_style())?;
        let (_, height) = titled.dim_in_pixel();
        let (area, note) = titled.split_vertically(height.saturating_sub(34));
        let builder = || {
            let mut b = ChartBuilder::on(&area);
            b.margin(14).x_label_area_size(52).y_label_area_size(72);
            b
        };
        // The plotting area's size in pixels depends only on the layout, not on the ranges:
        // measure it on a throw-away chart (building one draws nothing).
        let pixels = builder()
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)?
            .plotting_area()
            .dim_in_pixel();
        let (x_range, y_range) = equal_aspect_ranges(x_bounds, y_bounds, pixels, 0.12);
        // One step for both axes, so equal spans read alike.
        let decimals = tick_decimals(&x_range).max(tick_decimals(&y_range));
        let mut chart = builder().build_cartesian_2d(x_range, y_range)?;
        line_mesh(&mut chart, "I_d [A]", "I_q [A]", decimals, decimals)?;
        if let Some((points, r)) = &reference {
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    REFERENCE_COLOUR.stroke_width(3),
                ))?
                .label(format!("healthy twin reference: axis ratio {r:.3}"))
                .legend(swatch(REFERENCE_COLOUR));
        }
        chart
            .draw_series(LineSeries::new(
                log_points.iter().copied(),
                LOG_COLOUR.stroke_width(1),
            ))?
            .label(format!("log: axis ratio {ratio:.3}"))
            .legend(swatch(LOG_COLOUR));
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        note.draw(&Text::new(
            "axis ratio = sqrt(λmax/λmin) of the (I_d, I_q) covariance (PCA); 1 = circle",
            (86, 8),
            legend_style(),
        ))?;
        Ok(())
    })?;
    Ok(LocusFigure {
        svg,
        axis_ratio: ratio,
        reference_axis_ratio: reference_ratio,
    })
}

/// Checks a time series and returns it thinned for drawing.
fn prepare_time_series(
    what: &'static str,
    series: &TimeSeries,
) -> Result<(Vec<f64>, Vec<f64>), ReportError> {
    check_min_points(what, 2, series.t_s.len())?;
    check_len(what, series.t_s.len(), series.values.len())?;
    check_finite(what, &series.t_s)?;
    check_increasing(what, &series.t_s)?;
    check_finite(what, &series.values)?;
    Ok(decimate_min_max(
        &series.t_s,
        &series.values,
        MAX_LINE_POINTS,
    ))
}

/// Figure 3: the Park modulus `|I|` \[A\] over time \[s\], eq. (3), of the log and of the
/// optional healthy twin reference. The y axis spans the data (not zero), so that the 2f
/// ripple of a fault is visible, but at least 5 % of the mean modulus, so that a healthy
/// motor's tiny ripple or noise is not magnified to look like one.
///
/// # Errors
/// Mismatched lengths, fewer than 2 samples, or a non-finite value.
pub fn modulus_svg(log: &TimeSeries, reference: Option<&TimeSeries>) -> Result<Svg, ReportError> {
    const WHAT: &str = "Park modulus figure";
    const WHAT_REF: &str = "Park modulus figure (reference)";
    let (log_t, log_y) = prepare_time_series(WHAT, log)?;
    let reference = reference
        .map(|r| prepare_time_series(WHAT_REF, r))
        .transpose()?;
    let mut t_slices = vec![log_t.as_slice()];
    let mut y_slices = vec![log_y.as_slice()];
    if let Some((t, y)) = &reference {
        t_slices.push(t);
        y_slices.push(y);
    }
    let x_range = padded(bounds(t_slices), 0.0, 0.0);
    // At least 5 % of the mean modulus on the axis: a healthy motor's tiny ripple (or noise)
    // must not be blown up to look like a fault's.
    let (lo, hi) = bounds(y_slices);
    let min_span = 0.05 * (0.5 * (lo + hi)).abs();
    let (lo, hi) = if hi - lo < min_span {
        let mid = 0.5 * (lo + hi);
        (mid - 0.5 * min_span, mid + 0.5 * min_span)
    } else {
        (lo, hi)
    };
    let y_range = padded((lo, hi), 0.08, 0.35);
    let (x_decimals, y_decimals) = (tick_decimals(&x_range), tick_decimals(&y_range));
    render(WHAT, (960, 440), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption("Park modulus over time", caption_style())
            .margin(14)
            .x_label_area_size(52)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range, y_range)?;
        line_mesh(
            &mut chart,
            "time [s]",
            "Park modulus |I| [A]",
            x_decimals,
            y_decimals,
        )?;
        if let Some((t, y)) = &reference {
            chart
                .draw_series(LineSeries::new(
                    t.iter().copied().zip(y.iter().copied()),
                    REFERENCE_COLOUR.stroke_width(3),
                ))?
                .label("healthy twin reference")
                .legend(swatch(REFERENCE_COLOUR));
        }
        chart
            .draw_series(LineSeries::new(
                log_t.iter().copied().zip(log_y.iter().copied()),
                LOG_COLOUR.stroke_width(1),
            ))?
            .label("log")
            .legend(swatch(LOG_COLOUR));
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}

/// Checks an AMI curve and returns its points as `(lag, nats)`.
fn prepare_ami(what: &'static str, curve: &AmiCurve) -> Result<Vec<(f64, f64)>, ReportError> {
    check_min_points(what, 2, curve.lags.len())?;
    check_len(what, curve.lags.len(), curve.ami_nats.len())?;
    check_finite(what, &curve.ami_nats)?;
    if let Some(i) = curve.lags.windows(2).position(|w| w[1] <= w[0]) {
        return Err(ReportError::NotIncreasing { what, index: i + 1 });
    }
    Ok(curve
        .lags
        .iter()
        .map(|&l| l as f64)
        .zip(curve.ami_nats.iter().copied())
        .collect())
}

/// Figure 4: auto mutual information \[nats\] of the Park modulus over lag τ \[samples\],
/// eq. (4), for the log and the optional healthy twin reference, with the fault region of
/// eq. (10): a vertical line at location = Fs / (2 f̂) and the feature window shaded.
///
/// # Errors
/// Mismatched lengths, fewer than 2 lags, or a non-finite value or location.
pub fn ami_svg(
    log: &AmiCurve,
    reference: Option<&AmiCurve>,
    region: &FaultRegion,
) -> Result<Svg, ReportError> {
    const WHAT: &str = "auto mutual information figure";
    const WHAT_REF: &str = "auto mutual information figure (reference)";
    let log_points = prepare_ami(WHAT, log)?;
    let reference = reference.map(|r| prepare_ami(WHAT_REF, r)).transpose()?;
    check_finite(WHAT, &[region.location_lags])?;
    let (w_lo, w_hi) = (
        region.window_lags.0.min(region.window_lags.1) as f64,
        region.window_lags.0.max(region.window_lags.1) as f64,
    );
    let mut lags: Vec<f64> = log_points.iter().map(|p| p.0).collect();
    let mut nats: Vec<f64> = log_points.iter().map(|p| p.1).collect();
    if let Some(points) = &reference {
        lags.extend(points.iter().map(|p| p.0));
        nats.extend(points.iter().map(|p| p.1));
    }
    lags.extend([w_lo, w_hi, region.location_lags]);
    let x_range = padded(bounds([lags.as_slice()]), 0.0, 0.0);
    let (n_lo, n_hi) = bounds([nats.as_slice()]);
    let y_range = padded((n_lo.min(0.0), n_hi), 0.03, 0.45);
    let (y_lo, y_hi) = (y_range.start, y_range.end);
    let y_decimals = tick_decimals(&y_range);
    let location_label = match region.supply_hz {
        Some(f) => format!(
            "location = Fs/(2 f\u{302}) = {:.1} lags (f\u{302} = {f:.2} Hz)",
            region.location_lags
        ),
        None => format!(
            "location = Fs/(2 f\u{302}) = {:.1} lags",
            region.location_lags
        ),
    };
    let window_label = format!("feature window: lags {w_lo:.0} to {w_hi:.0}");
    render(WHAT, (960, 480), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Auto mutual information of the Park modulus",
                caption_style(),
            )
            .margin(14)
            .x_label_area_size(52)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range, y_range)?;
        line_mesh(
            &mut chart,
            "lag τ [samples]",
            "auto mutual information [nats]",
            0,
            y_decimals,
        )?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(w_lo, y_lo), (w_hi, y_hi)],
                REGION_COLOUR.mix(0.12).filled(),
            )))?
            .label(window_label.as_str())
            .legend(|(x, y)| {
                Rectangle::new(
                    [(x, y - 6), (x + 22, y + 6)],
                    REGION_COLOUR.mix(0.25).filled(),
                )
            });
        chart
            .draw_series(LineSeries::new(
                [(region.location_lags, y_lo), (region.location_lags, y_hi)],
                REGION_COLOUR.stroke_width(2),
            ))?
            .label(location_label.as_str())
            .legend(swatch(REGION_COLOUR));
        if let Some(points) = &reference {
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    REFERENCE_COLOUR.stroke_width(3),
                ))?
                .label("healthy twin reference")
                .legend(swatch(REFERENCE_COLOUR));
        }
        chart
            .draw_series(LineSeries::new(
                log_points.iter().copied(),
                LOG_COLOUR.stroke_width(2),
            ))?
            .label("log")
            .legend(swatch(LOG_COLOUR));
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}

/// A label formatter for a categorical axis: segment centre `i` shows `labels[i]`.
fn category_label(labels: &[String], value: &SegmentValue<i32>) -> String {
    match value {
        SegmentValue::CenterOf(i) => usize::try_from(*i)
            .ok()
            .and_then(|i| labels.get(i))
            .cloned()
            .unwrap_or_default(),
        _ => String::new(),
    }
}

/// Segment boundary `k` of a categorical axis of `n` segments (`0..=n`): the last one is
/// plotters' `Last`, after the final category.
fn edge(k: i32, n: i32) -> SegmentValue<i32> {
    if k >= n {
        SegmentValue::Last
    } else {
        SegmentValue::Exact(k)
    }
}

/// The rectangle of cell `(x, y)` of a categorical grid of `nx × ny` cells.
fn cell(x: i32, y: i32, nx: i32, ny: i32) -> [(SegmentValue<i32>, SegmentValue<i32>); 2] {
    [
        (edge(x, nx), edge(y, ny)),
        (edge(x + 1, nx), edge(y + 1, ny)),
    ]
}

/// Decimals for the tick labels of an axis spanning `range`: those of the tick step, found
/// as plotters finds it for its default of at most 10 labels (the finest of 1, 0.5, 0.2,
/// 0.1 × 10^k that leaves at most 10 ticks), so labels are distinct and carry no idle zeros.
fn tick_decimals(range: &std::ops::Range<f64>) -> usize {
    let span = (range.end - range.start).abs();
    if !(span > 0.0 && span.is_finite()) {
        return 2;
    }
    let fits = |step: f64| (span / step).floor() + 1.0 <= 10.0;
    let mut step = 10f64.powf(span.log10().ceil());
    'finer: loop {
        let coarse = step;
        for divisor in [2.0, 5.0, 10.0] {
            if !fits(coarse / divisor) {
                break 'finer;
            }
            step = coarse / divisor;
        }
    }
    (-step.log10() - 1e-9).ceil().clamp(0.0, 9.0) as usize
}

/// Linear blend of two colours, `w` in \[0, 1\] from `a` to `b`.
fn blend(a: RGBColor, b: RGBColor, w: f64) -> RGBColor {
    let w = w.clamp(0.0, 1.0);
    let mix = |x: u8, y: u8| (f64::from(x) + w * (f64::from(y) - f64::from(x))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Text that reads on a background: white on dark, black on light (by luma).
fn text_colour_on(background: RGBColor) -> RGBColor {
    let luma = 0.299 * f64::from(background.0)
        + 0.587 * f64::from(background.1)
        + 0.114 * f64::from(background.2);
    if luma < 140.0 {
        WHITE
    } else {
        BLACK
    }
}

/// Figure 5: a confusion matrix as a grid, rows the true class (first at the top), columns
/// the predicted class; each cell shows its count and its share of the row \[%\], shaded by
/// that share.
///
/// # Errors
/// No classes, or a row count other than the number of classes, or a row of another
/// length ([`ReportError::RaggedRow`]).
pub fn confusion_svg(confusion: &Confusion) -> Result<Svg, ReportError> {
    const WHAT: &str = "confusion matrix figure";
    let n = confusion.class_names.len();
    check_min_points(WHAT, 1, n)?;
    check_len(WHAT, n, confusion.counts.len())?;
    check_rows(WHAT, &confusion.counts, n)?;
    let n_i32 = i32::try_from(n).map_err(|_| ReportError::TooFewPoints {
        what: WHAT,
        needed: 1,
        found: 0,
    })?;
    // Rows top to bottom: row r is drawn at y = n - 1 - r.
    let y_names: Vec<String> = confusion.class_names.iter().rev().cloned().collect();
    let x_names = confusion.class_names.clone();
    let cell_px = 96;
    let width = (260 + n as u32 * cell_px).max(560);
    let height = 200 + n as u32 * cell_px;
    let title = if confusion.title.is_empty() {
        "Confusion matrix".to_owned()
    } else {
        format!("Confusion matrix: {}", confusion.title)
    };
    let total: u64 = confusion.counts.iter().flatten().sum();
    let correct: u64 = (0..n).map(|i| confusion.counts[i][i]).sum();
    let footer = if total > 0 {
        format!(
            "{correct} of {total} correct ({:.1} %); cells: count and % of the true class",
            100.0 * correct as f64 / total as f64
        )
    } else {
        "no samples".to_owned()
    };
    render(WHAT, (width, height), |root| {
        let titled = root.titled(&title, caption_style())?;
        let (_, h) = titled.dim_in_pixel();
        let (area, note) = titled.split_vertically(h.saturating_sub(30));
        let mut chart = ChartBuilder::on(&area)
            .margin(14)
            .margin_right(30)
            .x_label_area_size(56)
            .y_label_area_size(150)
            .build_cartesian_2d(
                (0..n_i32 - 1).into_segmented(),
                (0..n_i32 - 1).into_segmented(),
            )?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("predicted class")
            .y_desc("true class")
            .axis_desc_style(axis_title_style())
            .label_style(tick_style())
            .x_labels(n + 1)
            .y_labels(n + 1)
            .x_label_formatter(&|v| category_label(&x_names, v))
            .y_label_formatter(&|v| category_label(&y_names, v))
            .draw()?;
        let light = RGBColor(247, 251, 255);
        let dark = RGBColor(8, 69, 148);
        for (r, counts) in confusion.counts.iter().enumerate() {
            let row_total: u64 = counts.iter().sum();
            let y = n_i32 - 1 - r as i32;
            for (c, &count) in counts.iter().enumerate() {
                let x = c as i32;
                let share = if row_total > 0 {
                    count as f64 / row_total as f64
                } else {
                    0.0
                };
                let fill = blend(light, dark, share);
                chart.draw_series(std::iter::once(Rectangle::new(
                    cell(x, y, n_i32, n_i32),
                    fill.filled(),
                )))?;
                let ink = text_colour_on(fill);
                let centre = (SegmentValue::CenterOf(x), SegmentValue::CenterOf(y));
                let percent = if row_total > 0 {
                    format!("{:.1} %", 100.0 * share)
                } else {
                    "n/a".to_owned()
                };
                let big = (FONT, 22)
                    .into_font()
                    .style(FontStyle::Bold)
                    .color(&ink)
                    .pos(Pos::new(HPos::Center, VPos::Center));
                let small = (FONT, 16)
                    .into_font()
                    .color(&ink)
                    .pos(Pos::new(HPos::Center, VPos::Center));
                chart.draw_series(std::iter::once(
                    EmptyElement::at(centre)
                        + Text::new(count.to_string(), (0, -10), big)
                        + Text::new(percent, (0, 14), small),
                ))?;
            }
        }
        // Grid lines between the cells.
        for k in 0..=n_i32 {
            let at = edge(k, n_i32);
            let (first, last) = (edge(0, n_i32), edge(n_i32, n_i32));
            chart.draw_series([
                PathElement::new(
                    vec![(at.clone(), first.clone()), (at.clone(), last.clone())],
                    WHITE.stroke_width(2),
                ),
                PathElement::new(vec![(first, at.clone()), (last, at)], WHITE.stroke_width(2)),
            ])?;
        }
        note.draw(&Text::new(footer.as_str(), (20, 6), legend_style()))?;
        Ok(())
    })
}

/// Figure 6: a heat map (the detectability map: detection rate over μ × r_f) with the value
/// written in every cell and a colour scale (viridis) beside it.
///
/// # Errors
/// No rows or columns, a row count other than `y_labels.len()`, a row of another length than
/// `x_labels.len()`, an infinite value, or a non-finite or empty `value_range`.
pub fn heat_map_svg(map: &HeatMap) -> Result<Svg, ReportError> {
    const WHAT: &str = "heat map figure";
    let (nx, ny) = (map.x_labels.len(), map.y_labels.len());
    check_min_points(WHAT, 1, nx)?;
    check_min_points(WHAT, 1, ny)?;
    check_len(WHAT, ny, map.values.len())?;
    check_rows(WHAT, &map.values, nx)?;
    for (row, values) in map.values.iter().enumerate() {
        // NaN is "no value"; infinities are errors.
        if let Some(index) = values.iter().position(|v| v.is_infinite()) {
            return Err(ReportError::NonFinite {
                what: WHAT,
                index: row * nx + index,
            });
        }
    }
    let finite: Vec<f64> = map
        .values
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let (v_lo, v_hi) = match map.value_range {
        Some((lo, hi)) => {
            check_finite(WHAT, &[lo, hi])?;
            if hi <= lo {
                return Err(ReportError::DegenerateLocus {
                    what: "heat map colour scale (high must exceed low)",
                });
            }
            (lo, hi)
        }
        None => {
            let (lo, hi) = bounds([finite.as_slice()]);
            if hi > lo {
                (lo, hi)
            } else {
                (lo - 0.5, hi + 0.5)
            }
        }
    };
    let too_big = || ReportError::TooFewPoints {
        what: WHAT,
        needed: 1,
        found: 0,
    };
    let nx_i32 = i32::try_from(nx).map_err(|_| too_big())?;
    let ny_i32 = i32::try_from(ny).map_err(|_| too_big())?;
    let colour = |v: f64| -> RGBColor {
        let w = ((v - v_lo) / (v_hi - v_lo)).clamp(0.0, 1.0);
        ViridisRGB::get_color(w as f32)
    };
    let decimals = map.decimals.min(6);
    let cell_w = 84;
    let cell_h = 56;
    // Room for the longest row label (about 0.6 em per character) beside the axis title.
    let longest = map
        .y_labels
        .iter()
        .map(|l| l.chars().count())
        .max()
        .unwrap_or(0) as u32;
    let y_label_px = (40 + longest * TICK_PX * 6 / 10).max(96);
    let width = (204 + y_label_px + nx as u32 * cell_w).max(640);
    let height = 190 + ny as u32 * cell_h;
    render(WHAT, (width, height), |root| {
        let titled = root.titled(&map.title, caption_style())?;
        let (w, _) = titled.dim_in_pixel();
        let (area, scale_area) = titled.split_horizontally(w.saturating_sub(150));
        let mut chart = ChartBuilder::on(&area)
            .margin(14)
            .x_label_area_size(56)
            .y_label_area_size(y_label_px)
            .build_cartesian_2d(
                (0..nx_i32 - 1).into_segmented(),
                (0..ny_i32 - 1).into_segmented(),
            )?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(map.x_title.as_str())
            .y_desc(map.y_title.as_str())
            .axis_desc_style(axis_title_style())
            .label_style(tick_style())
            .x_labels(nx + 1)
            .y_labels(ny + 1)
            .x_label_formatter(&|v| category_label(&map.x_labels, v))
            .y_label_formatter(&|v| category_label(&map.y_labels, v))
            .draw()?;
        for (j, values) in map.values.iter().enumerate() {
            for (i, &v) in values.iter().enumerate() {
                let (x, y) = (i as i32, j as i32);
                let fill = if v.is_finite() {
                    colour(v)
                } else {
                    RGBColor(200, 200, 200)
                };
                chart.draw_series(std::iter::once(Rectangle::new(
                    cell(x, y, nx_i32, ny_i32),
                    fill.filled(),
                )))?;
                let text = if v.is_finite() {
                    format!("{v:.decimals$}")
                } else {
                    "n/a".to_owned()
                };
                let style = (FONT, 16)
                    .into_font()
                    .color(&text_colour_on(fill))
                    .pos(Pos::new(HPos::Center, VPos::Center));
                chart.draw_series(std::iter::once(Text::new(
                    text,
                    (SegmentValue::CenterOf(x), SegmentValue::CenterOf(y)),
                    style,
                )))?;
            }
        }
        draw_colour_scale(&scale_area, (v_lo, v_hi), &map.value_title, &colour)
    })
}

/// The colour bar of a heat map: 100 bands from `low` to `high` with a labelled axis.
fn draw_colour_scale(
    area: &Root<'_>,
    (low, high): (f64, f64),
    title: &str,
    colour: &dyn Fn(f64) -> RGBColor,
) -> DrawResult {
    let mut bar = ChartBuilder::on(area)
        .margin_top(14)
        .margin_bottom(14 + 56)
        .margin_left(10)
        .margin_right(6)
        .right_y_label_area_size(96)
        .build_cartesian_2d(0.0..1.0, low..high)?;
    let decimals = tick_decimals(&(low..high)).max(1);
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(title)
        .axis_desc_style(axis_title_style())
        .label_style(tick_style())
        .y_label_formatter(&|v| format!("{v:.decimals$}"))
        .draw()?;
    const BANDS: usize = 100;
    let step = (high - low) / BANDS as f64;
    bar.draw_series((0..BANDS).map(|k| {
        let v0 = low + k as f64 * step;
        Rectangle::new(
            [(0.0, v0), (1.0, v0 + step)],
            colour(v0 + 0.5 * step).filled(),
        )
    }))?;
    Ok(())
}
