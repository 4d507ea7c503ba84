//! Drawing [`RunData`] with `plotters`: each figure is written as SVG and
//! PNG. Text in PNGs is rendered with DejaVu Sans bundled in the binary
//! (crate `dejavu`), so no system font is needed.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::PlotError;
use super::model::{RunData, Track};

/// Font family every text uses (registered from the bundled font).
const FONT: &str = "sans-serif";

/// Event kinds not marked on trajectories (they concern the whole team).
const UNMARKED: &[&str] = &["PHASE_CHANGE", "INFO"];

/// Colours per vehicle (the "tab10" palette).
const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The figures drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Figure {
    /// Tracks over planned paths, with event markers.
    Trajectories,
    /// Distance to master against the constraint band, with the times TC1 is
    /// violated shaded, and the TC1 error against epsilon: two panels per slave.
    Distance,
    /// Speed per vehicle over time.
    Speed,
    /// Progress per member over time.
    Progress,
}

impl Figure {
    /// Every figure.
    pub const ALL: [Figure; 4] = [
        Figure::Trajectories,
        Figure::Distance,
        Figure::Speed,
        Figure::Progress,
    ];

    /// File stem.
    pub fn stem(self) -> &'static str {
        match self {
            Figure::Trajectories => "trajectories",
            Figure::Distance => "distance_to_master",
            Figure::Speed => "speed",
            Figure::Progress => "progress",
        }
    }

    fn size(self, data: &RunData) -> (u32, u32) {
        match self {
            Figure::Trajectories => (1000, 900),
            Figure::Distance => {
                let panels = u32::try_from(slaves(data).len().clamp(1, 12)).unwrap_or(1);
                (1000, 60 + 460 * panels)
            }
            Figure::Speed | Figure::Progress => (1000, 500),
        }
    }
}

fn register_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Draw("cannot load the bundled font".to_string()))
    }
}

/// Draws every figure into `dir` (created if missing) as `<stem>.svg` and
/// `<stem>.png`; returns the files written.
pub fn render_all(data: &RunData, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    register_font()?;
    std::fs::create_dir_all(dir).map_err(|e| PlotError::Io(dir.to_path_buf(), e))?;
    let mut written = Vec::new();
    for figure in Figure::ALL {
        let size = figure.size(data);
        let svg = dir.join(format!("{}.svg", figure.stem()));
        {
            let root = SVGBackend::new(&svg, size).into_drawing_area();
            draw(figure, &root, data)?;
            root.present().map_err(draw_error)?;
        }
        written.push(svg);
        let png = dir.join(format!("{}.png", figure.stem()));
        {
            let root = BitMapBackend::new(&png, size).into_drawing_area();
            draw(figure, &root, data)?;
            root.present().map_err(draw_error)?;
        }
        written.push(png);
    }
    Ok(written)
}

/// Draws one figure on any backend.
pub fn draw<DB: DrawingBackend>(
    figure: Figure,
    root: &DrawingArea<DB, Shift>,
    data: &RunData,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(draw_error)?;
    match figure {
        Figure::Trajectories => trajectories(root, data),
        Figure::Distance => distance(root, data),
        Figure::Speed => speed(root, data),
        Figure::Progress => progress(root, data),
    }
}

fn draw_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// The legend every panel draws: a framed, lightly opaque box of the series labels.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    font_size: u32,
    position: SeriesLabelPosition,
) -> Result<(), PlotError> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, font_size))
        .position(position)
        .draw()
        .map_err(draw_error)
}

fn colour(data: &RunData, vehicle: &str) -> RGBColor {
    let mut names: Vec<&str> = data
        .vehicles
        .iter()
        .map(|t| t.vehicle.as_str())
        .chain(data.paths.iter().map(|p| p.vehicle.as_str()))
        .chain(data.members.iter().map(|m| m.vehicle.as_str()))
        .collect();
    names.sort_unstable();
    names.dedup();
    let index = names.iter().position(|n| *n == vehicle).unwrap_or(0);
    COLOURS[index % COLOURS.len()]
}

/// A range around finite values, padded; `fallback` if there are none.
fn span(values: impl Iterator<Item = f64>, pad: f64, fallback: Range<f64>) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return fallback;
    }
    let margin = ((hi - lo) * pad).max(0.5);
    (lo - margin)..(hi + margin)
}

fn note<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, text: &str) -> Result<(), PlotError> {
    let (w, h) = root.dim_in_pixel();
    let x = i32::try_from(w / 3).unwrap_or(0);
    let y = i32::try_from(h / 2).unwrap_or(0);
    root.draw(&Text::new(text.to_string(), (x, y), (FONT, 20)))
        .map_err(draw_error)
}

fn time_span(data: &RunData) -> Range<f64> {
    let times = data
        .vehicles
        .iter()
        .flat_map(|t| t.samples.iter().map(|s| s.t))
        .chain(
            data.members
                .iter()
                .flat_map(|m| m.samples.iter().map(|s| s.t)),
        );
    span(times, 0.02, 0.0..1.0)
}

fn trajectories<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &RunData,
) -> Result<(), PlotError> {
    let easts = data
        .vehicles
        .iter()
        .flat_map(|t| t.samples.iter().map(|s| s.east))
        .chain(
            data.paths
                .iter()
                .flat_map(|p| p.points.iter().map(|q| q[0])),
        );
    let norths = data
        .vehicles
        .iter()
        .flat_map(|t| t.samples.iter().map(|s| s.north))
        .chain(
            data.paths
                .iter()
                .flat_map(|p| p.points.iter().map(|q| q[1])),
        );
    let (x, y) = equal_aspect(
        span(easts, 0.08, -10.0..10.0),
        span(norths, 0.08, -10.0..10.0),
        root.dim_in_pixel(),
    );
    let mut chart = ChartBuilder::on(root)
        .caption("Trajectories over planned paths", (FONT, 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x, y)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .x_desc("East [m]")
        .y_desc("North [m]")
        .label_style((FONT, 14))
        .draw()
        .map_err(draw_error)?;
    for path in &data.paths {
        let c = colour(data, &path.vehicle);
        let points: Vec<(f64, f64)> = path.points.iter().map(|p| (p[0], p[1])).collect();
        chart
            .draw_series(DashedLineSeries::new(
                points.clone(),
                8,
                6,
                c.mix(0.6).stroke_width(1),
            ))
            .map_err(draw_error)?
            .label(format!("{} planned", path.vehicle))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.mix(0.6)));
        chart
            .draw_series(points.iter().map(|p| Cross::new(*p, 4, c.mix(0.6))))
            .map_err(draw_error)?;
    }
    for track in &data.vehicles {
        let c = colour(data, &track.vehicle);
        let points: Vec<(f64, f64)> = track.samples.iter().map(|s| (s.east, s.north)).collect();
        chart
            .draw_series(LineSeries::new(points.clone(), c.stroke_width(2)))
            .map_err(draw_error)?
            .label(track.vehicle.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        if let (Some(first), Some(last)) = (points.first(), points.last()) {
            chart
                .draw_series([Circle::new(*first, 5, c.filled())])
                .map_err(draw_error)?;
            chart
                .draw_series([TriangleMarker::new(*last, 6, c.filled())])
                .map_err(draw_error)?;
        }
    }
    // Labels of one vehicle's events are stacked so they do not overlap.
    let mut stacked: std::collections::HashMap<&str, i32> = std::collections::HashMap::new();
    for event in &data.events {
        if UNMARKED.contains(&event.kind.as_str()) {
            continue;
        }
        for vehicle in &event.vehicles {
            let Some(p) = data
                .track(vehicle)
                .and_then(|t: &Track| t.position_at(event.t))
            else {
                continue;
            };
            let row = stacked.entry(vehicle.as_str()).or_insert(0);
            let label = format!("{} {:.0}s", event.label(), event.t);
            chart
                .draw_series([EmptyElement::at(p)
                    + Circle::new((0, 0), 7, BLACK.stroke_width(2))
                    + Text::new(label, (10, -8 + 15 * *row), (FONT, 13))])
                .map_err(draw_error)?;
            *row += 1;
        }
    }
    legend(&mut chart, 14, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

/// Widens one of the ranges so a metre is as long on both axes.
fn equal_aspect(x: Range<f64>, y: Range<f64>, (w, h): (u32, u32)) -> (Range<f64>, Range<f64>) {
    // Plot area without labels and margins (as set in `trajectories`).
    let pw = f64::from(w.saturating_sub(90).max(1));
    let ph = f64::from(h.saturating_sub(110).max(1));
    let (sx, sy) = (x.end - x.start, y.end - y.start);
    let scale = (sx / pw).max(sy / ph);
    let (cx, cy) = ((x.start + x.end) / 2.0, (y.start + y.end) / 2.0);
    let (hx, hy) = (scale * pw / 2.0, scale * ph / 2.0);
    ((cx - hx)..(cx + hx), (cy - hy)..(cy + hy))
}

fn slaves(data: &RunData) -> Vec<&super::model::MemberSeries> {
    data.members.iter().filter(|m| !m.master).collect()
}

fn distance<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &RunData,
) -> Result<(), PlotError> {
    let slaves = slaves(data);
    if slaves.is_empty() {
        return note(root, "no formation status (slaves) in this run");
    }
    let (title, body) = root.split_vertically(50);
    title
        .titled(
            "Distance to master and band; TC1 error / epsilon (what the coordinator checks)",
            (FONT, 20),
        )
        .map_err(draw_error)?;
    let panels = body.split_evenly((slaves.len(), 1));
    let t = time_span(data);
    for (whole, member) in panels.iter().zip(slaves) {
        let (panel, lower) = whole.split_vertically(whole.dim_in_pixel().1 * 3 / 5);
        let panel = &panel;
        let c = colour(data, &member.vehicle);
        let ok: Vec<_> = member
            .samples
            .iter()
            .filter(|s| s.distance_to_master.is_finite())
            .collect();
        let band: Vec<_> = member
            .samples
            .iter()
            .filter(|s| s.desired_distance.is_finite() && s.epsilon.is_finite())
            .collect();
        let values = ok
            .iter()
            .map(|s| s.distance_to_master)
            .chain(band.iter().flat_map(|s| {
                [
                    s.desired_distance - s.epsilon,
                    s.desired_distance + s.epsilon,
                ]
            }));
        let y = span(values, 0.1, 0.0..10.0);
        let mut chart = ChartBuilder::on(panel)
            .caption(member.vehicle.clone(), (FONT, 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(t.clone(), y)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .x_desc("Time [s]")
            .y_desc("Distance [m]")
            .label_style((FONT, 13))
            .draw()
            .map_err(draw_error)?;
        if band.len() >= 2 {
            let mut outline: Vec<(f64, f64)> = band
                .iter()
                .map(|s| (s.t, s.desired_distance + s.epsilon))
                .collect();
            outline.extend(
                band.iter()
                    .rev()
                    .map(|s| (s.t, s.desired_distance - s.epsilon)),
            );
            chart
                .draw_series([Polygon::new(outline, RGBColor(120, 200, 120).mix(0.3))])
                .map_err(draw_error)?
                .label("d_ms ± epsilon")
                .legend(|(x, y)| {
                    Rectangle::new(
                        [(x, y - 5), (x + 20, y + 5)],
                        RGBColor(120, 200, 120).mix(0.3).filled(),
                    )
                });
            chart
                .draw_series(DashedLineSeries::new(
                    band.iter().map(|s| (s.t, s.desired_distance)),
                    6,
                    4,
                    RGBColor(60, 120, 60).stroke_width(1),
                ))
                .map_err(draw_error)?
                .label("d_ms")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(60, 120, 60))
                });
        }
        // The coordinator's TC1 verdict (error > epsilon), whatever the distance.
        let violated = violations(&member.samples);
        let (y0, y1) = (chart.y_range().start, chart.y_range().end);
        if !violated.is_empty() {
            chart
                .draw_series(violated.iter().map(|&(a, b)| {
                    Rectangle::new([(a, y0), (b, y1)], RGBColor(230, 60, 60).mix(0.18).filled())
                }))
                .map_err(draw_error)?
                .label("TC1 violated (error > epsilon)")
                .legend(|(x, y)| {
                    Rectangle::new(
                        [(x, y - 5), (x + 20, y + 5)],
                        RGBColor(230, 60, 60).mix(0.18).filled(),
                    )
                });
        }
        chart
            .draw_series(LineSeries::new(
                ok.iter().map(|s| (s.t, s.distance_to_master)),
                c.stroke_width(2),
            ))
            .map_err(draw_error)?
            .label("distance to master")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        let y_top = chart.y_range().end;
        let y_bottom = chart.y_range().start;
        for (row, event) in data
            .events
            .iter()
            .filter(|e| {
                e.vehicles.contains(&member.vehicle) && !UNMARKED.contains(&e.kind.as_str())
            })
            .enumerate()
        {
            chart
                .draw_series(LineSeries::new(
                    [(event.t, y_bottom), (event.t, y_top)],
                    BLACK.mix(0.4),
                ))
                .map_err(draw_error)?;
            // Rows of three keep labels of close events apart.
            let dy = 2 + 14 * i32::try_from(row % 3).unwrap_or(0);
            chart
                .draw_series([EmptyElement::at((event.t, y_top))
                    + Text::new(event.label(), (3, dy), (FONT, 12))])
                .map_err(draw_error)?;
        }
        legend(&mut chart, 12, SeriesLabelPosition::UpperRight)?;
        error_panel(&lower, member, t.clone(), &violated)?;
    }
    Ok(())
}

/// Time intervals `[start, end)` where the member's TC1 error exceeds epsilon.
fn violations(samples: &[super::model::StatusSample]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut open: Option<f64> = None;
    for s in samples {
        let bad = s.error.is_finite() && s.epsilon.is_finite() && s.error > s.epsilon;
        match (bad, open) {
            (true, None) => open = Some(s.t),
            (false, Some(a)) => {
                out.push((a, s.t));
                open = None;
            }
            _ => {}
        }
    }
    if let (Some(a), Some(last)) = (open, samples.last()) {
        out.push((a, last.t));
    }
    out
}

/// TC1 error in units of epsilon over time, with the bound at 1.
fn error_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    member: &super::model::MemberSeries,
    t: Range<f64>,
    violated: &[(f64, f64)],
) -> Result<(), PlotError> {
    let pts: Vec<(f64, f64)> = member
        .samples
        .iter()
        .filter(|s| s.error.is_finite() && s.epsilon.is_finite() && s.epsilon > 0.0)
        .map(|s| (s.t, s.error / s.epsilon))
        .collect();
    if pts.is_empty() {
        return note(area, "no TC1 error in this run (older file)");
    }
    let top = pts.iter().map(|p| p.1).fold(1.2, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{}: TC1 error / epsilon", member.vehicle),
            (FONT, 16),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(t.clone(), 0.0..top)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .x_desc("Time [s]")
        .y_desc("error / epsilon")
        .label_style((FONT, 13))
        .draw()
        .map_err(draw_error)?;
    chart
        .draw_series(violated.iter().map(|&(a, b)| {
            Rectangle::new(
                [(a, 0.0), (b, top)],
                RGBColor(230, 60, 60).mix(0.18).filled(),
            )
        }))
        .map_err(draw_error)?;
    chart
        .draw_series(DashedLineSeries::new(
            [(t.start, 1.0), (t.end, 1.0)],
            6,
            4,
            RGBColor(200, 40, 40).stroke_width(1),
        ))
        .map_err(draw_error)?
        .label("epsilon")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(200, 40, 40)));
    chart
        .draw_series(LineSeries::new(pts, BLACK.stroke_width(2)))
        .map_err(draw_error)?
        .label("TC1 error / epsilon")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    legend(&mut chart, 12, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

fn time_series<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &RunData,
    title: &str,
    y_desc: &str,
    series: Vec<(String, Vec<(f64, f64)>)>,
    y_fallback: Range<f64>,
) -> Result<(), PlotError> {
    if series.iter().all(|(_, s)| s.is_empty()) {
        return note(root, &format!("no data for {}", title.to_lowercase()));
    }
    let y = span(
        series.iter().flat_map(|(_, s)| s.iter().map(|p| p.1)),
        0.05,
        y_fallback,
    );
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(time_span(data), y)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .x_desc("Time [s]")
        .y_desc(y_desc)
        .label_style((FONT, 14))
        .draw()
        .map_err(draw_error)?;
    // Vehicles often fly the same curve (speed, progress): each line is drawn
    // narrower than the one before, so the earlier ones stay visible as edges.
    let count = series.len();
    for (index, (vehicle, points)) in series.into_iter().enumerate() {
        let c = colour(data, &vehicle);
        let width = u32::try_from(count.saturating_sub(index))
            .unwrap_or(1)
            .saturating_mul(2)
            .clamp(2, 8);
        chart
            .draw_series(LineSeries::new(points, c.stroke_width(width)))
            .map_err(draw_error)?
            .label(vehicle)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(width))
            });
    }
    legend(&mut chart, 14, SeriesLabelPosition::LowerRight)?;
    Ok(())
}

fn speed<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &RunData,
) -> Result<(), PlotError> {
    let series = data
        .vehicles
        .iter()
        .map(|t| {
            let points = t
                .samples
                .iter()
                .filter_map(|s| s.speed.filter(|v| v.is_finite()).map(|v| (s.t, v)))
                .collect();
            (t.vehicle.clone(), points)
        })
        .collect();
    time_series(root, data, "Speed", "Speed [m/s]", series, 0.0..2.0)
}

fn progress<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &RunData,
) -> Result<(), PlotError> {
    let series = data
        .members
        .iter()
        .map(|m| {
            let points = m
                .samples
                .iter()
                .filter(|s| s.progress.is_finite() && s.progress >= 0.0)
                .map(|s| (s.t, s.progress))
                .collect();
            (m.vehicle.clone(), points)
        })
        .collect();
    time_series(root, data, "Progress", "Progress [%]", series, 0.0..100.0)
}
