//! SVG plots with plotters: the arm's initial and final configuration with the object,
//! the obstacles and each point's compliance ellipse, and the time responses.

use std::path::Path;

use multipoint::kinematics::TaskSpace;
use multipoint::simulation::Trace;
use nalgebra::{Matrix2, Point3, SymmetricEigen};
use plotters::prelude::*;

/// A plane the configuration is drawn in: two base axes (0 = x, 1 = y, 2 = z).
#[derive(Debug, Clone, Copy)]
pub struct View {
    pub name: &'static str,
    pub axes: [usize; 2],
}

/// The views of a task space: planar in its plane; spatial front (XZ) and top (XY).
pub fn views(space: TaskSpace) -> Vec<View> {
    match space {
        TaskSpace::Planar => vec![View {
            name: "XY plane",
            axes: [0, 1],
        }],
        TaskSpace::Spatial => vec![
            View {
                name: "front (XZ)",
                axes: [0, 2],
            },
            View {
                name: "top (XY)",
                axes: [0, 1],
            },
        ],
    }
}

/// One drawn arm configuration: the joint/link origins along the chain.
pub struct ArmShape {
    pub label: String,
    pub color: RGBColor,
    pub polyline: Vec<Point3<f64>>,
}

/// A point with its translational compliance in base axes (3 × 3), if bounded.
pub struct PointMark {
    pub name: String,
    pub position: Point3<f64>,
    pub compliance: Option<nalgebra::Matrix3<f64>>,
}

/// Everything a configuration plot shows.
pub struct Configuration {
    pub title: String,
    pub arms: Vec<ArmShape>,
    pub points: Vec<PointMark>,
    /// Obstacle names and surface points (base frame).
    pub obstacles: Vec<(String, Vec<Point3<f64>>)>,
    /// The contact point, where the object sits.
    pub object: Option<Point3<f64>>,
    /// Ellipses show the displacement under a force of this magnitude (N).
    pub ellipse_force: f64,
}

type PlotResult = Result<(), Box<dyn std::error::Error>>;

/// 2-D convex hull (monotone chain), counter-clockwise.
fn hull(mut p: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut lower: Vec<(f64, f64)> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0.0 {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<(f64, f64)> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0.0 {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// The ellipse `{C u : |u| = 1}` of a 2 × 2 compliance, times `force`, around `c`.
fn ellipse(c: (f64, f64), m: &Matrix2<f64>, force: f64) -> Vec<(f64, f64)> {
    let e = SymmetricEigen::new(*m);
    (0..=64)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 64.0;
            let u = nalgebra::Vector2::new(a.cos(), a.sin());
            let d = e.eigenvectors
                * nalgebra::Matrix2::from_diagonal(&e.eigenvalues.map(|v| v.max(0.0)))
                * u
                * force;
            (c.0 + d.x, c.1 + d.y)
        })
        .collect()
}

/// Writes the configuration plot (one panel per view).
pub fn configuration(path: &Path, space: TaskSpace, cfg: &Configuration) -> PlotResult {
    let views = views(space);
    let root = SVGBackend::new(path, (640 * views.len() as u32, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(&cfg.title, ("sans-serif", 18))?;
    let panels = root.split_evenly((1, views.len()));
    for (view, area) in views.iter().zip(panels.iter()) {
        let [ax, ay] = view.axes;
        let pr = |p: &Point3<f64>| (p[ax], p[ay]);
        // Equal aspect: a square range around everything drawn.
        let mut all: Vec<(f64, f64)> = cfg
            .arms
            .iter()
            .flat_map(|a| a.polyline.iter().map(pr))
            .collect();
        all.extend(cfg.obstacles.iter().flat_map(|(_, v)| v.iter().map(pr)));
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in &all {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let half = 0.5 * (x1 - x0).max(y1 - y0) * 1.15 + 0.05;
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let names = ["x [m]", "y [m]", "z [m]"];
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!(
                    "{}: initial (grey), final (blue); ellipses: displacement under {:.3} N",
                    view.name, cfg.ellipse_force
                ),
                ("sans-serif", 13),
            )
            .margin(12)
            .x_label_area_size(32)
            .y_label_area_size(48)
            .build_cartesian_2d((cx - half)..(cx + half), (cy - half)..(cy + half))?;
        chart
            .configure_mesh()
            .x_desc(names[ax])
            .y_desc(names[ay])
            .light_line_style(WHITE)
            .draw()?;
        for (name, verts) in &cfg.obstacles {
            let h = hull(verts.iter().map(pr).collect());
            chart
                .draw_series(std::iter::once(Polygon::new(
                    h.clone(),
                    RGBColor(230, 120, 110).mix(0.5).filled(),
                )))?
                .label(format!("obstacle {name}"))
                .legend(|(x, y)| {
                    Rectangle::new(
                        [(x, y - 4), (x + 12, y + 4)],
                        RGBColor(230, 120, 110).filled(),
                    )
                });
        }
        if let Some(o) = cfg.object {
            let (x, y) = pr(&o);
            let s = 0.03;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - s, y - s), (x + s, y + s)],
                    RGBColor(120, 170, 230).mix(0.5).filled(),
                )))?
                .label("object (at the contact)")
                .legend(|(x, y)| {
                    Rectangle::new(
                        [(x, y - 4), (x + 12, y + 4)],
                        RGBColor(120, 170, 230).filled(),
                    )
                });
        }
        for arm in &cfg.arms {
            let line: Vec<(f64, f64)> = arm.polyline.iter().map(pr).collect();
            let color = arm.color;
            chart
                .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))?
                .label(arm.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                });
            chart.draw_series(line.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
        }
        for p in &cfg.points {
            let c = pr(&p.position);
            chart.draw_series(std::iter::once(Cross::new(c, 5, BLACK.stroke_width(2))))?;
            chart.draw_series(std::iter::once(Text::new(
                p.name.clone(),
                (c.0 + 0.01, c.1 + 0.01),
                ("sans-serif", 12),
            )))?;
            if let Some(m) = &p.compliance {
                let m2 = Matrix2::new(m[(ax, ax)], m[(ax, ay)], m[(ay, ax)], m[(ay, ay)]);
                chart.draw_series(LineSeries::new(
                    ellipse(c, &m2, cfg.ellipse_force),
                    RGBColor(40, 140, 60).stroke_width(1),
                ))?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// Writes the time responses: for each point its displacement rows in its own frame
/// (translations and rotations in separate panels), and the obstacle clearance if any.
pub fn responses(
    path: &Path,
    title: &str,
    trace: &Trace,
    clearance: Option<(&[String], &[Vec<f64>])>,
) -> PlotResult {
    let rows = multipoint::simulation::row_names(trace.space);
    let l = rows.len();
    let translational: Vec<usize> = (0..l).filter(|&r| !rows[r].starts_with("r")).collect();
    let rotational: Vec<usize> = (0..l).filter(|&r| rows[r].starts_with("r")).collect();
    let n = trace.point_names.len();
    let panels = 2 * n + usize::from(clearance.is_some());
    let root = SVGBackend::new(path, (900, 260 * panels as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 18))?;
    let areas = root.split_evenly((panels, 1));
    let t_end = trace.time.last().copied().unwrap_or(1.0).max(1e-9);
    let palette = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
    ];
    let draw = |area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
                caption: String,
                unit: &str,
                series: Vec<(String, Vec<(f64, f64)>)>|
     -> PlotResult {
        let (mut y0, mut y1) = (f64::MAX, f64::MIN);
        for (_, s) in &series {
            for &(_, y) in s {
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        if !(y0.is_finite() && y1.is_finite()) {
            (y0, y1) = (-1.0, 1.0);
        }
        let pad = 0.1 * (y1 - y0).max(1e-6);
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 14))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_end, (y0 - pad)..(y1 + pad))?;
        chart.configure_mesh().x_desc("t [s]").y_desc(unit).draw()?;
        for (i, (label, s)) in series.into_iter().enumerate() {
            let color = palette[i % palette.len()];
            chart
                .draw_series(LineSeries::new(s, color.stroke_width(2)))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    };
    for (p, name) in trace.point_names.iter().enumerate() {
        for (k, (set, unit)) in [
            (&translational, "displacement [m]"),
            (&rotational, "rotation [rad]"),
        ]
        .into_iter()
        .enumerate()
        {
            let series = set
                .iter()
                .map(|&r| {
                    let s = trace
                        .time
                        .iter()
                        .zip(&trace.displacement)
                        .map(|(t, d)| (*t, d[p][r]))
                        .collect();
                    (rows[r].to_string(), s)
                })
                .collect();
            draw(
                &areas[2 * p + k],
                format!("{name}: displacement in its own frame"),
                unit,
                series,
            )?;
        }
    }
    if let Some((names, per)) = clearance {
        let series = names
            .iter()
            .enumerate()
            .map(|(o, name)| {
                let s = trace
                    .time
                    .iter()
                    .zip(per)
                    .map(|(t, d)| (*t, d[o]))
                    .collect();
                (format!("{name}: nearest link"), s)
            })
            .collect();
        draw(
            &areas[2 * n],
            "distance to the obstacles".into(),
            "distance [m]",
            series,
        )?;
    }
    root.present()?;
    Ok(())
}

/// The colour map shared with the sweep's 3D page ([`multipoint::replay::colormap`]).
fn viridis(t: f64) -> RGBColor {
    let [r, g, b] = multipoint::replay::colormap::viridis(t);
    RGBColor(r, g, b)
}

/// A metric over a grid of two joints: `cells[iy][ix]` at `xs[ix]`, `ys[iy]`, coloured
/// from its smallest to its largest finite value (grey where a cell has none), with a
/// colour bar.
pub struct Heatmap<'a> {
    pub title: String,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub xs: &'a [f64],
    pub ys: &'a [f64],
    pub cells: &'a [Vec<f64>],
    pub value_label: &'a str,
}

/// The cell edges around grid values: midpoints, the ends half a step out (a lone value
/// gets a unit-wide cell).
fn edges(values: &[f64]) -> Vec<f64> {
    match values {
        [] => vec![],
        [v] => vec![v - 0.5, v + 0.5],
        _ => {
            let n = values.len();
            let mut e = vec![values[0] - (values[1] - values[0]) / 2.0];
            e.extend(values.windows(2).map(|w| (w[0] + w[1]) / 2.0));
            e.push(values[n - 1] + (values[n - 1] - values[n - 2]) / 2.0);
            e
        }
    }
}

/// Writes a heatmap as SVG.
pub fn heatmap(path: &Path, map: &Heatmap<'_>) -> PlotResult {
    let root = SVGBackend::new(path, (760, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(&map.title, ("sans-serif", 18))?;
    let (area, bar) = root.split_horizontally(640);
    let (ex, ey) = (edges(map.xs), edges(map.ys));
    let range = |e: &[f64]| {
        let (a, b) = (e[0], e[e.len() - 1]);
        a.min(b)..a.max(b)
    };
    let finite = map
        .cells
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let scale = |v: f64| multipoint::replay::colormap::unit(v, lo, hi);
    let mut chart = ChartBuilder::on(&area)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(range(&ex), range(&ey))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(map.x_label)
        .y_desc(map.y_label)
        .draw()?;
    chart.draw_series(map.cells.iter().enumerate().flat_map(|(iy, row)| {
        let (ex, ey) = (&ex, &ey);
        row.iter().enumerate().map(move |(ix, v)| {
            let color = if v.is_finite() {
                viridis(scale(*v))
            } else {
                let [r, g, b] = multipoint::replay::colormap::NO_VALUE;
                RGBColor(r, g, b)
            };
            Rectangle::new([(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])], color.filled())
        })
    }))?;
    // The colour bar: lo at the bottom, hi at the top.
    if lo <= hi {
        let top = if hi > lo { hi } else { lo + 1.0 };
        let mut legend = ChartBuilder::on(&bar)
            .margin(10)
            .margin_left(0)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..1.0, lo..top)?;
        legend
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(map.value_label)
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .y_label_formatter(&|v| format!("{v:.3}"))
            .draw()?;
        let steps = 64;
        legend.draw_series((0..steps).map(|k| {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            Rectangle::new(
                [(0.0, lo + (top - lo) * a), (1.0, lo + (top - lo) * b)],
                viridis(a).filled(),
            )
        }))?;
    }
    root.present()?;
    Ok(())
}
