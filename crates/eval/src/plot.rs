//! Minimal PNG line plots (log-log or linear axes, one curve per series, a legend), drawn
//! with an 8x8 bitmap font so that they need no system fonts.

use anyhow::Result;
use font8x8::UnicodeFonts;
use std::path::Path;

pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
}

const W: u32 = 800;
const H: u32 = 560;
const L: u32 = 80;
const R: u32 = 220;
const T: u32 = 40;
const B: u32 = 60;
const COLOURS: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [80, 80, 80],
    [188, 189, 34],
    [23, 190, 207],
];

struct Canvas(Vec<u8>);

impl Canvas {
    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as u32) < W && (y as u32) < H {
            let i = ((y as u32 * W + x as u32) * 3) as usize;
            self.0[i..i + 3].copy_from_slice(&c);
        }
    }
    fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3]) {
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as i64).max(1);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let (x, y) = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
            for (dx, dy) in [(0, 0), (1, 0), (0, 1)] {
                self.put(x as i64 + dx, y as i64 + dy, c);
            }
        }
    }
    fn text(&mut self, x: i64, y: i64, s: &str, c: [u8; 3]) {
        for (k, ch) in s.chars().enumerate() {
            if let Some(g) = font8x8::BASIC_FONTS.get(ch) {
                for (row, bits) in g.iter().enumerate() {
                    for col in 0..8 {
                        if bits & (1 << col) != 0 {
                            self.put(x + 8 * k as i64 + col, y + row as i64, c);
                        }
                    }
                }
            }
        }
    }
}

fn fmt_tick(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-2) {
        format!("{v:.0e}")
    } else {
        format!("{v}")
    }
}

/// The data range of each axis (in log10 where the axis is logarithmic) and its mapping
/// to pixels.
struct Axes {
    x: (f64, f64),
    y: (f64, f64),
    log_x: bool,
    log_y: bool,
}

impl Axes {
    fn px(&self, x: f64) -> f64 {
        L as f64 + (x - self.x.0) / (self.x.1 - self.x.0) * (W - L - R) as f64
    }
    fn py(&self, y: f64) -> f64 {
        T as f64 + (1.0 - (y - self.y.0) / (self.y.1 - self.y.0)) * (H - T - B) as f64
    }
    /// Whether a data point can be drawn (finite, and positive on a log axis).
    fn shows(&self, (x, y): (f64, f64)) -> bool {
        x.is_finite() && y.is_finite() && (!self.log_x || x > 0.0) && (!self.log_y || y > 0.0)
    }
    /// A data point in pixels.
    fn at(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (self.px(tx(x, self.log_x)), self.py(tx(y, self.log_y)))
    }
}

fn tx(v: f64, log: bool) -> f64 {
    if log {
        v.log10()
    } else {
        v
    }
}

/// Whole decades on a log axis, 5% margins on a linear one.
fn pad(a: f64, b: f64, log: bool) -> (f64, f64) {
    if log {
        (a.floor(), b.ceil().max(a.floor() + 1.0))
    } else {
        let d = (b - a).max(1e-9) * 0.05;
        (a - d, b + d)
    }
}

/// Grid and ticks: decades on log axes, ten steps on linear ones.
fn ticks((a, b): (f64, f64), log: bool) -> Vec<f64> {
    if log {
        (a as i64..=b as i64).map(|e| e as f64).collect()
    } else {
        (0..=10).map(|k| a + (b - a) * k as f64 / 10.0).collect()
    }
}

const BLACK: [u8; 3] = [0, 0, 0];
const GREY: [u8; 3] = [220, 220, 220];

impl Plot {
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let mut c = Canvas(vec![255u8; (W * H * 3) as usize]);
        let axes = self.axes();
        self.draw_frame(&mut c, &axes);
        for (k, s) in self.series.iter().enumerate() {
            draw_series(&mut c, &axes, k, s);
        }
        crate::write_rgb8_png(path, W, H, &c.0)
    }

    /// The axes that hold every drawable point ([0, 1] each when there is none).
    fn axes(&self) -> Axes {
        let mut axes = Axes {
            x: (f64::MAX, f64::MIN),
            y: (f64::MAX, f64::MIN),
            log_x: self.log_x,
            log_y: self.log_y,
        };
        let pts: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .filter(|&p| axes.shows(p))
            .map(|(x, y)| (tx(x, self.log_x), tx(y, self.log_y)))
            .collect();
        for (x, y) in &pts {
            axes.x = (axes.x.0.min(*x), axes.x.1.max(*x));
            axes.y = (axes.y.0.min(*y), axes.y.1.max(*y));
        }
        if pts.is_empty() {
            (axes.x, axes.y) = ((0.0, 1.0), (0.0, 1.0));
        }
        axes.x = pad(axes.x.0, axes.x.1, self.log_x);
        axes.y = pad(axes.y.0, axes.y.1, self.log_y);
        axes
    }

    /// Grid, tick labels, the two axis lines, the title and the axis labels.
    fn draw_frame(&self, c: &mut Canvas, a: &Axes) {
        for t in ticks(a.x, self.log_x) {
            c.line((a.px(t), T as f64), (a.px(t), (H - B) as f64), GREY);
            let v = if self.log_x {
                10f64.powf(t)
            } else {
                (t * 100.0).round() / 100.0
            };
            c.text(a.px(t) as i64 - 12, (H - B + 8) as i64, &fmt_tick(v), BLACK);
        }
        for t in ticks(a.y, self.log_y) {
            c.line((L as f64, a.py(t)), ((W - R) as f64, a.py(t)), GREY);
            let v = if self.log_y {
                10f64.powf(t)
            } else {
                (t * 1000.0).round() / 1000.0
            };
            c.text(8, a.py(t) as i64 - 4, &fmt_tick(v), BLACK);
        }
        c.line((L as f64, T as f64), (L as f64, (H - B) as f64), BLACK);
        c.line(
            (L as f64, (H - B) as f64),
            ((W - R) as f64, (H - B) as f64),
            BLACK,
        );
        c.text(L as i64, 12, &self.title, BLACK);
        c.text((L + 200) as i64, (H - 24) as i64, &self.x_label, BLACK);
        c.text(8, (T - 16) as i64, &self.y_label, BLACK);
    }
}

/// Series `k`: its points as crosses joined by lines, and its legend entry.
fn draw_series(c: &mut Canvas, a: &Axes, k: usize, s: &Series) {
    let col = COLOURS[k % COLOURS.len()];
    let mut prev: Option<(f64, f64)> = None;
    for &q in s.points.iter().filter(|&&q| a.shows(q)) {
        let p = a.at(q);
        for d in -2..=2 {
            c.put(p.0 as i64 + d, p.1 as i64, col);
            c.put(p.0 as i64, p.1 as i64 + d, col);
        }
        if let Some(q) = prev {
            c.line(q, p, col);
        }
        prev = Some(p);
    }
    let ly = (T + 12 * k as u32) as i64;
    c.line(
        ((W - R + 10) as f64, ly as f64 + 4.0),
        ((W - R + 26) as f64, ly as f64 + 4.0),
        col,
    );
    c.text((W - R + 30) as i64, ly, &s.name, BLACK);
}
