//! A scenario file that lists its followers explicitly, as a generator or a
//! person writes one for a large team: one `[[follower]]` table per follower
//! with every key a follower has (`pose`, `offset`, `estimate`, `controller`,
//! `gains`, `xi`, and a `robot` override on every fourth), and a `[topology]`
//! path `1–2–…–n` whose first follower hears the leader, one edge a line. It is
//! the workload of the loading benchmark (`benches/load.rs`).

use std::fmt::Write;

/// The scenario file of `n` followers (`n ≥ 1`) in two columns behind the
/// leader, 0.5 m apart, each starting a few centimetres off its place.
pub fn explicit(n: usize) -> String {
    let mut text = String::with_capacity(200 * n + 1000);
    text.push_str(
        "name = \"explicit-listing\"\n\
         duration = 0.1\ndt = 0.01\nsample = 0.1\n\n\
         [reference]\npose = [0.0, 0.0, 0.6]\nv = \"3.25 - 0.25*cos(0.24*t)\"\nomega = 0.0\n\n\
         [leader]\npose = [0.0, 0.0, 0.6]\ncontroller = \"bioinspired\"\ngains = [0.5, 1.6, 2.0]\n\n\
         [estimator]\nmode = \"distributed\"\nxi = [1.0, 1.0, 1.0]\nalpha = 20.0\nbeta = 5.0\n",
    );
    let (sin, cos) = 0.6_f64.sin_cos();
    for k in 1..=n {
        let offset = [
            -0.5 * k.div_ceil(2) as f64,
            if k % 2 == 1 { 0.5 } else { -0.5 },
        ];
        // A deterministic start error of up to ±5 cm in each coordinate.
        let jitter = |m: usize| ((k * m) % 11) as f64 * 0.01 - 0.05;
        let x = cos * offset[0] - sin * offset[1] + jitter(7);
        let y = sin * offset[0] + cos * offset[1] + jitter(13);
        let _ = write!(
            text,
            "\n[[follower]]\npose = [{x:.4}, {y:.4}, 0.6]\noffset = [{:?}, {:?}]\n\
             estimate = [0.0, 0.0, 0.6, 3.0]\ncontroller = \"bioinspired\"\n\
             gains = [2.0, 3.0, 5.0]\nxi = [1.0, 1.0, 2.0]\n",
            offset[0], offset[1],
        );
        if k.is_multiple_of(4) {
            text.push_str("robot = { max_speed = 4.0, max_turn_rate = 3.0 }\n");
        }
    }
    text.push_str("\n[topology]\nleader = [1]\nedges = [\n");
    for k in 1..n {
        let _ = writeln!(text, "  [{k}, {}],", k + 1);
    }
    text.push_str("]\n");
    text
}
