use proptest::prelude::*;

use super::*;

/// A bond kind with the paper's material (or a stiffer, heavier voxel 2 when asymmetric).
fn coeffs(symmetric: bool) -> BondCoeffs {
    let (e1, e2) = if symmetric { (5e6, 5e6) } else { (5e6, 8e6) };
    let l = 0.05;
    let e = 2.0 * e1 * e2 / (e1 + e2);
    let (m1, m2) = (125.0, if symmetric { 125.0 } else { 180.0 });
    let d = |k: f64, m: f64| 2.0 * (k * m).sqrt();
    let (a1, a2, b1, b2, b3) = (
        e * l,
        e * l * l * l / 6.0 / 2.0,
        e * l,
        e * l * l / 2.0,
        e * l * l * l / 6.0,
    );
    let c = BondConst {
        symmetric,
        e1_f32: e1 as f32 as f64,
        e2_f32: e2 as f32 as f64,
        length: l,
        cs_area_sum: 2.0 * l * l,
        a1,
        a2,
        b1,
        b2,
        b3,
        d_a1_m: [d(a1, m1), d(a1, m2)],
        d_a2_i: [d(a2, m1 * l * l / 6.0), d(a2, m2 * l * l / 6.0)],
        d_b1_m: [d(b1, m1), d(b1, m2)],
        d_b2_fm: [d(b2, m1 * l / 2.0), d(b2, m2 * l / 2.0)],
        d_b3_i: [d(b3, m1 * l * l / 6.0), d(b3, m2 * l * l / 6.0)],
    };
    BondCoeffs::new(&c, 1.0, 0.0032, Trig::Libm)
}

fn quat(v: [f64; 3]) -> Quat {
    let angle = length(v);
    if angle == 0.0 {
        return Quat::IDENTITY;
    }
    let s = (0.5 * angle).sin() / angle;
    Quat::new((0.5 * angle).cos(), v[0] * s, v[1] * s, v[2] * s)
}

/// One bond's inputs: the two ends' positions, rotation vectors and sizes, and the memory.
#[derive(Clone, Debug)]
struct Case {
    d: [f64; 3],
    turn1: [f64; 3],
    turn2: [f64; 3],
    scale: [f64; 2],
    small: bool,
    last: [f64; 9],
    symmetric: bool,
}

fn case() -> impl Strategy<Value = Case> {
    let v = |r: f64| proptest::array::uniform3(-r..r);
    (
        v(0.02),
        prop_oneof![v(0.004), v(0.3)],
        prop_oneof![v(0.004), v(0.3)],
        proptest::array::uniform2(0.045..0.056f64),
        any::<bool>(),
        proptest::array::uniform9(-1e-3..1e-3f64),
        any::<bool>(),
    )
        .prop_map(|(d, turn1, turn2, scale, small, last, symmetric)| Case {
            d: [0.05 + d[0], d[1], d[2]],
            turn1,
            turn2,
            scale,
            small,
            last,
            symmetric,
        })
}

fn memory(c: &Case) -> BondMemory {
    let l = c.last;
    BondMemory {
        small_angle: c.small,
        last_pos2: [l[0], l[1], l[2]],
        last_angle1: [l[3], l[4], l[5]],
        last_angle2: [l[6], l[7], l[8]],
    }
}

/// The bits of everything a bond update produces.
fn bits(out: &BondOutput, strain: f64, mem: &BondMemory) -> Vec<u64> {
    let mut v = vec![strain.to_bits(), u64::from(mem.small_angle)];
    for x in out.force.iter().chain(&out.moment) {
        v.extend(x.iter().map(|c| c.to_bits()));
    }
    for x in [mem.last_pos2, mem.last_angle1, mem.last_angle2] {
        v.extend(x.iter().map(|c| c.to_bits()));
    }
    v
}

fn lane<const A: usize>(cases: [&Case; 2], damping: bool) -> [Vec<u64>; 2] {
    let p1 = [0.3, 0.1, 0.2];
    let pos: Vec<V3> = cases
        .iter()
        .map(|_| p1)
        .chain(
            cases
                .iter()
                .map(|c| [p1[0] + c.d[0], p1[1] + c.d[1], p1[2] + c.d[2]]),
        )
        .collect();
    let orient: Vec<Quat> = cases
        .iter()
        .map(|c| c.turn1)
        .chain(cases.iter().map(|c| c.turn2))
        .map(quat)
        .collect();
    let scale: Vec<f64> = cases
        .iter()
        .map(|c| c.scale[0])
        .chain(cases.iter().map(|c| c.scale[1]))
        .collect();
    let [a, b] = cases.map(memory);
    let pair = |x: V3, y: V3| std::array::from_fn(|i| F64x2::new([x[i], y[i]]));
    let mut mem = BondMemory::<F64x2> {
        small_angle: F64x2::mask([a.small_angle, b.small_angle]),
        last_pos2: pair(a.last_pos2, b.last_pos2),
        last_angle1: pair(a.last_angle1, b.last_angle1),
        last_angle2: pair(a.last_angle2, b.last_angle2),
    };
    let k = BondCoeffs::lanes(&coeffs(cases[0].symmetric), &coeffs(cases[1].symmetric));
    let e1 = End::gather(&pos, &orient, &scale, [0, 1]);
    let e2 = End::gather(&pos, &orient, &scale, [2, 3]);
    let mut out = BondOutput::default();
    let strain = update::<F64x2, A>(&k, &mut mem, &e1, &e2, damping, &mut out);
    std::array::from_fn(|l| {
        let pick = |v: V3<F64x2>| v.map(|c| c.lanes()[l]);
        let one = BondOutput {
            force: out.force.map(pick),
            moment: out.moment.map(pick),
        };
        let m = BondMemory {
            small_angle: mem.small_angle.mask_lanes()[l],
            last_pos2: pick(mem.last_pos2),
            last_angle1: pick(mem.last_angle1),
            last_angle2: pick(mem.last_angle2),
        };
        bits(&one, strain.lanes()[l], &m)
    })
}

fn single<const A: usize>(c: &Case, damping: bool) -> Vec<u64> {
    let q1 = quat(c.turn1);
    let q2 = quat(c.turn2);
    let p1 = [0.3, 0.1, 0.2];
    let end = |p: V3, q: Quat, s: f64| End {
        pos: p,
        q,
        scale: s,
    };
    let e1 = end(p1, q1, c.scale[0]);
    let e2 = end(
        [p1[0] + c.d[0], p1[1] + c.d[1], p1[2] + c.d[2]],
        q2,
        c.scale[1],
    );
    let mut mem = memory(c);
    let k = coeffs(c.symmetric);
    let mut out = BondOutput::default();
    let strain = update::<f64, A>(&k, &mut mem, &e1, &e2, damping, &mut out);
    bits(&out, strain, &mem)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// A bond gives the same bits alone and in either lane of a pair, whatever its partner
    /// (small or large angle, switching mode or not, symmetric or not).
    #[test]
    fn lanes_are_bit_identical_to_single_bonds(a in case(), b in case(), damping in any::<bool>()) {
        let [la, lb] = lane::<1>([&a, &b], damping);
        prop_assert_eq!(la, single::<1>(&a, damping));
        prop_assert_eq!(lb, single::<1>(&b, damping));
        let [la, lb] = lane::<2>([&b, &a], damping);
        prop_assert_eq!(la, single::<2>(&b, damping));
        prop_assert_eq!(lb, single::<2>(&a, damping));
    }
}
