//! docs/temperature.md §3.3 interpolation tests: nodes, midpoints, continuity, the out-of-range policies, and
//! the cached segment against a fresh binary search.

mod common;

use common::*;
use sins_model::CompensationFlags as F;
use sins_tempcomp::{
    ModelInfo, ModelSpec, OutOfRange, PAPER_LAYOUT, Pchip, PiecewiseLinear, RangeGuard, RbfNetwork,
    SegmentCursor, TemperatureModel,
};

fn eval<M: TemperatureModel<9, Scalar = f64>>(m: &M, t: f64) -> [f64; 9] {
    let mut out = [0.0; 9];
    m.evaluate(&mut M::Cursor::default(), t, &mut out);
    out
}

#[test]
fn node_values_are_returned_exactly_at_the_nodes() {
    let table = truth_table();
    let pwl = PiecewiseLinear::new(&table, &PAPER_LAYOUT).unwrap();
    let pchip = Pchip::new(&table, &PAPER_LAYOUT).unwrap();
    for (k, &t) in table.temperatures_c().iter().enumerate() {
        let want: [f64; 9] = core::array::from_fn(|j| table.params(k).unwrap()[PAPER_LAYOUT[j]]);
        assert_eq!(eval(&pwl, t), want, "pwl at node {k}");
        assert_eq!(eval(&pchip, t), want, "pchip at node {k}");
    }
    // The RBF with λ = 0 interpolates (to the conditioning of Φ); with the default ridge nearly.
    let rbf = RbfNetwork::with(&table, &PAPER_LAYOUT, 13.0, 0.0).unwrap();
    for (k, &t) in table.temperatures_c().iter().enumerate() {
        let v = eval(&rbf, t);
        for j in 0..9 {
            let want = table.params(k).unwrap()[PAPER_LAYOUT[j]];
            assert!(
                (v[j] - want).abs() <= 1e-12 * want.abs().max(1e-9),
                "rbf node {k} param {j}: {} vs {want}",
                v[j]
            );
        }
    }
}

#[test]
fn midpoint_is_the_mean_of_its_two_nodes_and_the_function_is_continuous() {
    let table = truth_table();
    let pwl = PiecewiseLinear::new(&table, &PAPER_LAYOUT).unwrap();
    let t = table.temperatures_c();
    for k in 0..t.len() - 1 {
        let mid = eval(&pwl, 0.5 * (t[k] + t[k + 1]));
        for j in 0..9 {
            let (a, b) = (
                table.params(k).unwrap()[PAPER_LAYOUT[j]],
                table.params(k + 1).unwrap()[PAPER_LAYOUT[j]],
            );
            // v_k + s_k h/2 against (a + b)/2: a few roundings of the larger magnitude.
            assert!(
                (mid[j] - 0.5 * (a + b)).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs()),
                "segment {k} param {j}"
            );
        }
    }
    // Continuity: 1e-9 °C below and at each node agree to 1e-8 of the parameter's size (a
    // slope of order size/10 °C moves it by 1e-10; a real jump would be of order the size).
    for model in [ModelSpec::PiecewiseLinear, ModelSpec::Pchip] {
        let m = model.build(&table, &PAPER_LAYOUT).unwrap();
        for k in 1..t.len() {
            let below = t[k] - 1e-9;
            let (vb, va) = (eval(&m, below), eval(&m, t[k]));
            for j in 0..9 {
                let size = (0..t.len())
                    .map(|n| table.params(n).unwrap()[PAPER_LAYOUT[j]].abs())
                    .fold(0.0, f64::max);
                assert!(
                    (vb[j] - va[j]).abs() <= 1e-8 * size,
                    "{} node {k} param {j}: jump {:e}",
                    m.name(),
                    vb[j] - va[j]
                );
            }
        }
    }
}

#[test]
fn out_of_range_policies_at_ten_degrees_beyond_each_end() {
    let table = truth_table();
    let pwl = PiecewiseLinear::new(&table, &PAPER_LAYOUT).unwrap();
    let (lo, hi) = table.range_c();
    let t = table.temperatures_c();
    let line = |k0: usize, k1: usize, anchor: usize, x: f64| -> [f64; 9] {
        core::array::from_fn(|j| {
            let (a, b) = (
                table.params(k0).unwrap()[PAPER_LAYOUT[j]],
                table.params(k1).unwrap()[PAPER_LAYOUT[j]],
            );
            table.params(anchor).unwrap()[PAPER_LAYOUT[j]]
                + (b - a) / (t[k1] - t[k0]) * (x - t[anchor])
        })
    };
    let n = t.len();
    let close = |a: [f64; 9], b: [f64; 9]| {
        a.iter()
            .zip(&b)
            .all(|(x, y)| (x - y).abs() <= 1e-15 * y.abs().max(1e-12))
    };
    for (policy, below_expected, above_expected, limit) in [
        (
            OutOfRange::Clamp,
            line(0, 1, 0, lo),
            line(n - 2, n - 1, n - 1, hi),
            true,
        ),
        (
            OutOfRange::Extrapolate,
            line(0, 1, 0, lo - 10.0),
            line(n - 2, n - 1, n - 1, hi + 10.0),
            false,
        ),
        (
            OutOfRange::default(),
            line(0, 1, 0, lo - 5.0),
            line(n - 2, n - 1, n - 1, hi + 5.0),
            true,
        ),
    ] {
        let guard = RangeGuard::<f64>::new(policy, lo, hi).unwrap();
        for (temp, expected) in [(lo - 10.0, below_expected), (hi + 10.0, above_expected)] {
            let (te, flags) = guard.apply(temp);
            let v = eval(&pwl, te);
            assert!(
                close(v, expected),
                "{policy:?} at {temp}: {v:?} vs {expected:?}"
            );
            assert!(
                flags.contains(F::TEMPERATURE_OUT_OF_RANGE),
                "{policy:?}: always flagged"
            );
            assert_eq!(
                flags.contains(F::EXTRAPOLATION_LIMIT_REACHED),
                limit,
                "{policy:?}"
            );
        }
        // Inside the range nothing is flagged and nothing moves.
        let (te, flags) = guard.apply(20.0);
        assert_eq!((te, flags), (20.0, F::empty()));
    }
    // Clamp gives exactly the end node values.
    let guard = RangeGuard::<f64>::new(OutOfRange::Clamp, lo, hi).unwrap();
    let v = eval(&pwl, guard.apply(hi + 10.0).0);
    assert_eq!(
        v,
        core::array::from_fn(|j| table.params(n - 1).unwrap()[PAPER_LAYOUT[j]])
    );
    // A NaN is flagged and stays NaN.
    let (te, flags) = guard.apply(f64::NAN);
    assert!(te.is_nan() && flags.contains(F::NON_FINITE_TEMPERATURE));
    assert!(eval(&pwl, te).iter().all(|x| x.is_nan()));
}

#[test]
fn cached_segment_is_bit_identical_to_a_fresh_binary_search() {
    let table = truth_table();
    let pwl = PiecewiseLinear::new(&table, &PAPER_LAYOUT).unwrap();
    let pchip = Pchip::new(&table, &PAPER_LAYOUT).unwrap();
    let mut rng = Rng(0x9E3779B97F4A7C15);
    let mut cursor = SegmentCursor::default();
    let mut cursor_pchip = SegmentCursor::default();
    let mut t = 20.0;
    let mut visited = [false; 6];
    for step in 0..200_000 {
        // A random walk across the whole table and beyond, with occasional jumps and node hits.
        t += (rng.next() - 0.5) * 0.8;
        if step % 5000 == 0 {
            t = -30.0 + rng.next() * 100.0;
        }
        if step % 997 == 0 {
            t = NODES_C[step % 6];
        }
        let (mut cached, mut fresh) = ([0.0; 9], [0.0; 9]);
        pwl.evaluate(&mut cursor, t, &mut cached);
        let k = pwl.breakpoints().segment_by_search(t);
        pwl.evaluate_in(k, t, &mut fresh, sins_tempcomp::Arithmetic::Separate);
        assert_eq!(cached.map(f64::to_bits), fresh.map(f64::to_bits), "t = {t}");
        assert_eq!(cursor.segment(), Some(k));
        visited[k] = true;
        let mut c2 = [0.0; 9];
        pchip.evaluate(&mut cursor_pchip, t, &mut c2);
        let mut f2 = [0.0; 9];
        pchip.evaluate(&mut SegmentCursor::default(), t, &mut f2);
        assert_eq!(c2.map(f64::to_bits), f2.map(f64::to_bits), "pchip t = {t}");
    }
    assert!(visited.iter().all(|&v| v), "the walk covered every segment");
}

#[test]
fn pchip_does_not_overshoot_monotone_data() {
    // Between two nodes PCHIP stays within the node values where the data are monotone.
    let table = truth_table();
    let pchip = Pchip::new(&table, &PAPER_LAYOUT).unwrap();
    let t = table.temperatures_c();
    for k in 0..t.len() - 1 {
        for j in 0..9 {
            let (a, b) = (
                table.params(k).unwrap()[PAPER_LAYOUT[j]],
                table.params(k + 1).unwrap()[PAPER_LAYOUT[j]],
            );
            let (lo, hi) = (a.min(b), a.max(b));
            for s in 1..20 {
                let v = eval(&pchip, t[k] + (t[k + 1] - t[k]) * s as f64 / 20.0)[j];
                assert!(
                    v >= lo - 1e-15 * hi.abs() && v <= hi + 1e-15 * hi.abs(),
                    "segment {k} param {j}"
                );
            }
        }
    }
}
