//! How the figures look: the font, the sizes and margins (px), the robots'
//! colours and strokes, and how numbers are printed on them.

use crate::palette::{self, LEADER_COLOR, REFERENCE_COLOR};
use formation::model::robot::Robot;
use plotters::style::RGBColor;

/// The font family every text is drawn in (the embedded [`FONT_BYTES`]).
pub(super) const FONT: &str = "sans-serif";
/// DejaVu Sans, embedded so that a figure looks the same on every machine.
pub(super) static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Figure width, px.
pub(super) const WIDTH: u32 = 1200;
pub(super) const TITLE_SIZE: u32 = 28;
/// The smallest a long title may shrink to.
pub(super) const MIN_TITLE_SIZE: u32 = 16;
pub(super) const CAPTION_SIZE: u32 = 22;
pub(super) const AXIS_SIZE: u32 = 20;
pub(super) const TICK_SIZE: u32 = 16;
pub(super) const LEGEND_SIZE: u32 = 16;
pub(super) const NOTE_SIZE: u32 = 15;
/// Chart margin on each side, px.
pub(super) const MARGIN: u32 = 20;
/// Right chart margin, px (room for the last x tick label).
pub(super) const MARGIN_RIGHT: u32 = 40;
/// Height of the x label area (tick labels and axis label), px.
pub(super) const X_LABEL_AREA: u32 = 55;
/// Width of the y label area (tick labels and axis label), px.
pub(super) const Y_LABEL_AREA: u32 = 95;

/// The colour `#rrggbb` (lowercase hexadecimal digits).
const fn rgb(hex: &str) -> RGBColor {
    const fn digit(c: u8) -> u8 {
        match c {
            b'0'..=b'9' => c - b'0',
            b'a'..=b'f' => c - b'a' + 10,
            _ => panic!("not a lowercase hexadecimal digit"),
        }
    }
    const fn byte(b: &[u8], at: usize) -> u8 {
        digit(b[at]) * 16 + digit(b[at + 1])
    }
    let b = hex.as_bytes();
    RGBColor(byte(b, 1), byte(b, 3), byte(b, 5))
}

/// The virtual reference robot.
pub(super) const REFERENCE: RGBColor = rgb(REFERENCE_COLOR);
/// The leader.
pub(super) const LEADER: RGBColor = rgb(LEADER_COLOR);
/// Formation snapshot links.
pub(super) const LINK: RGBColor = RGBColor(150, 150, 150);
/// Legend entries that stand for every robot's curves of a kind.
pub(super) const ANY_ROBOT: RGBColor = RGBColor(110, 110, 110);
/// A limit's lines, when the robots share it.
pub(super) const LIMIT: RGBColor = RGBColor(40, 40, 40);
/// Obstacles, their keep-out rings and the arena's walls.
pub(super) const OBSTACLE: RGBColor = RGBColor(90, 90, 90);
/// The opacity of an obstacle's fill.
pub(super) const DISC_OPACITY: f64 = 0.35;
/// The stroke of where the robots' centres may not go: around obstacles and
/// inside the walls.
pub(super) const KEEP_OUT_STROKE: Stroke = Stroke::Dashed(6, 4);
/// The opacity of a shaded interval.
pub(super) const BAND_OPACITY: f64 = 0.12;
/// The opacity of a shaded interval's strip along the top of the chart.
pub(super) const STRIP_OPACITY: f64 = 0.75;
/// The height of that strip, px.
pub(super) const STRIP: i32 = 5;

/// Follower number `id`'s (from 1) colour.
pub(super) fn id_color(id: usize) -> RGBColor {
    rgb(palette::robot_color(Robot::numbered(id)))
}

/// Robot number `k`'s (0 the leader) name in a legend: `leader` or `r<k>`.
pub(super) fn robot_label(k: usize) -> String {
    if k == 0 {
        "leader".to_owned()
    } else {
        follower_name(k)
    }
}

/// Follower number `id`'s (from 1) name: `r<id>`.
pub(super) fn follower_name(id: usize) -> String {
    format!("r{id}")
}

/// Run `k` of a comparison, when a line stands for a whole run.
pub(super) fn run_color(k: usize) -> RGBColor {
    rgb(palette::follower_color(k))
}

/// How a curve is stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Stroke {
    Solid,
    /// Dashes and gaps, px.
    Dashed(u32, u32),
}

/// The reference's stroke.
pub(super) const REFERENCE_STROKE: Stroke = Stroke::Dashed(10, 6);
/// The stroke of a controller's command beside the velocity applied.
pub(super) const COMMAND_STROKE: Stroke = Stroke::Dashed(7, 5);
/// The stroke of a limit's lines.
pub(super) const LIMIT_STROKE: Stroke = Stroke::Dashed(12, 6);

/// Run `k` of a comparison, when colours stand for robots: solid, then dashed.
pub(super) fn run_stroke(k: usize) -> Stroke {
    match k {
        0 => Stroke::Solid,
        k => [
            Stroke::Dashed(14, 6),
            Stroke::Dashed(4, 4),
            Stroke::Dashed(20, 4),
        ][(k - 1) % 3],
    }
}

/// `v` with at most `decimals` decimals, without trailing zeros.
pub(super) fn trimmed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::{LEADER, REFERENCE, id_color, rgb};
    use plotters::style::RGBColor;

    #[test]
    fn the_figures_draw_the_palette() {
        assert_eq!(rgb("#0a0bff"), RGBColor(10, 11, 255));
        assert_eq!(REFERENCE, RGBColor(80, 80, 80));
        assert_eq!(LEADER, RGBColor(214, 39, 40));
        let followers = [
            RGBColor(31, 119, 180),
            RGBColor(44, 160, 44),
            RGBColor(255, 127, 14),
            RGBColor(148, 103, 189),
            RGBColor(140, 86, 75),
            RGBColor(23, 190, 207),
            RGBColor(227, 119, 194),
            RGBColor(188, 189, 34),
        ];
        for id in 1..=17 {
            assert_eq!(id_color(id), followers[(id - 1) % 8], "follower {id}");
        }
    }
}
