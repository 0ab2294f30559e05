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

impl Plot {
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let mut c = Canvas(vec![255u8; (W * H * 3) as usize]);
        let tx = |v: f64, log: bool| if log { v.log10() } else { v };
        let pts: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .filter(|(x, y)| {
                x.is_finite()
                    && y.is_finite()
                    && (!self.log_x || *x > 0.0)
                    && (!self.log_y || *y > 0.0)
            })
            .map(|(x, y)| (tx(x, self.log_x), tx(y, self.log_y)))
            .collect();
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (x, y) in &pts {
            x0 = x0.min(*x);
            x1 = x1.max(*x);
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
        if pts.is_empty() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        let pad = |a: f64, b: f64, log: bool| {
            if log {
                (a.floor(), b.ceil().max(a.floor() + 1.0))
            } else {
                let d = (b - a).max(1e-9) * 0.05;
                (a - d, b + d)
            }
        };
        (x0, x1) = pad(x0, x1, self.log_x);
        (y0, y1) = pad(y0, y1, self.log_y);
        let (pw, ph) = ((W - L - R) as f64, (H - T - B) as f64);
        let px = |x: f64| L as f64 + (x - x0) / (x1 - x0) * pw;
        let py = |y: f64| T as f64 + (1.0 - (y - y0) / (y1 - y0)) * ph;
        let black = [0, 0, 0];
        let grey = [220, 220, 220];
        // Grid and ticks: decades on log axes, ten steps on linear ones.
        let ticks = |a: f64, b: f64, log: bool| -> Vec<f64> {
            if log {
                (a as i64..=b as i64).map(|e| e as f64).collect()
            } else {
                (0..=10).map(|k| a + (b - a) * k as f64 / 10.0).collect()
            }
        };
        for t in ticks(x0, x1, self.log_x) {
            c.line((px(t), T as f64), (px(t), (H - B) as f64), grey);
            let v = if self.log_x {
                10f64.powf(t)
            } else {
                (t * 100.0).round() / 100.0
            };
            c.text(px(t) as i64 - 12, (H - B + 8) as i64, &fmt_tick(v), black);
        }
        for t in ticks(y0, y1, self.log_y) {
            c.line((L as f64, py(t)), ((W - R) as f64, py(t)), grey);
            let v = if self.log_y {
                10f64.powf(t)
            } else {
                (t * 1000.0).round() / 1000.0
            };
            c.text(8, py(t) as i64 - 4, &fmt_tick(v), black);
        }
        c.line((L as f64, T as f64), (L as f64, (H - B) as f64), black);
        c.line(
            (L as f64, (H - B) as f64),
            ((W - R) as f64, (H - B) as f64),
            black,
        );
        c.text(L as i64, 12, &self.title, black);
        c.text((L + 200) as i64, (H - 24) as i64, &self.x_label, black);
        c.text(8, (T - 16) as i64, &self.y_label, black);
        for (k, s) in self.series.iter().enumerate() {
            let col = COLOURS[k % COLOURS.len()];
            let mut prev: Option<(f64, f64)> = None;
            for &(x, y) in &s.points {
                if !(x.is_finite() && y.is_finite())
                    || (self.log_x && x <= 0.0)
                    || (self.log_y && y <= 0.0)
                {
                    continue;
                }
                let p = (px(tx(x, self.log_x)), py(tx(y, self.log_y)));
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
            c.text((W - R + 30) as i64, ly, &s.name, black);
        }
        crate::write_rgb8_png(path, W, H, &c.0)
    }
}
