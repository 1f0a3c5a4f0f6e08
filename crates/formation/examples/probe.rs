use formation::cholesky::*;
use std::time::Instant;
fn main() {
    let k: usize = std::env::args().nth(1).unwrap().parse().unwrap();
    let path = std::env::args().nth(2).is_some();
    let (n, mut t) = if path { (k, Vec::new()) } else { (k * k, Vec::new()) };
    if path {
        for i in 0..n { let d = if i == 0 {1.0} else {0.0} + if i > 0 {1.0} else {0.0} + if i + 1 < n {1.0} else {0.0}; t.push((i, i, d)); if i + 1 < n { t.push((i + 1, i, -1.0)); } }
    } else {
        for r in 0..k { for c in 0..k { let i = r * k + c; let mut d = if i == 0 {1.0} else {0.0};
            if r > 0 { d += 1.0 } if c > 0 { d += 1.0 }
            if r + 1 < k { d += 1.0; t.push((i + k, i, -1.0)); }
            if c + 1 < k { d += 1.0; t.push((i + 1, i, -1.0)); }
            t.push((i, i, d)); } }
    }
    let t0 = Instant::now();
    let f = SparseCholesky::new(n, t).unwrap();
    println!("n {n} factor {:?} entries {} ({} B/robot) heap {} B/robot", t0.elapsed(), f.stored_entries(), f.stored_entries() * 8 / n, f.heap_bytes() / n);
    let mut w = f.workspace();
    for (i, r) in w.rhs_mut().iter_mut().enumerate() { *r = [i as f64, 1.0, -1.0]; }
    for par in [false, true] {
        let t0 = Instant::now();
        let reps = 10;
        for _ in 0..reps { f.solve(&mut w, par); }
        println!("parallel {par}: solve {:?}", t0.elapsed() / reps);
    }
}
