//! Bad input to every test is a typed error, never a panic or a NaN.

use bha_lab::stats::{
    describe, dunn, kruskal, shapiro, wilcoxon, wilcoxon_with, StatsError, WilcoxonMethod,
};

const BAD: [f64; 3] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

#[test]
fn one_sample_tests_reject_empty_and_non_finite() {
    assert_eq!(describe(&[]), Err(StatsError::Empty { sample: 0 }));
    assert_eq!(shapiro(&[]), Err(StatsError::Empty { sample: 0 }));
    for bad in BAD {
        let x = [1.0, 2.0, bad, 4.0];
        assert!(matches!(
            describe(&x),
            Err(StatsError::NonFinite {
                sample: 0,
                index: 2,
                ..
            })
        ));
        assert!(matches!(
            shapiro(&x),
            Err(StatsError::NonFinite {
                sample: 0,
                index: 2,
                ..
            })
        ));
    }
}

#[test]
fn describe_needs_two_values() {
    assert_eq!(
        describe(&[1.0]),
        Err(StatsError::TooFew {
            test: "describe",
            need: 2,
            got: 1
        })
    );
}

#[test]
fn describe_of_a_constant_sample_has_a_zero_width_interval() {
    // scipy's t.interval returns NaN for scale 0; the degenerate interval is what it means.
    let d = describe(&[3.0; 7]).unwrap();
    assert_eq!((d.std, d.ci95), (0.0, (3.0, 3.0)));
}

#[test]
fn shapiro_needs_3_to_5000_distinct_values() {
    assert_eq!(
        shapiro(&[1.0, 2.0]),
        Err(StatsError::TooFew {
            test: "shapiro",
            need: 3,
            got: 2
        })
    );
    let big: Vec<f64> = (0..5001).map(f64::from).collect();
    assert_eq!(
        shapiro(&big),
        Err(StatsError::TooMany {
            test: "shapiro",
            max: 5000,
            got: 5001
        })
    );
    assert_eq!(
        shapiro(&[2.5; 10]),
        Err(StatsError::Constant { test: "shapiro" })
    );
}

#[test]
fn wilcoxon_rejects_bad_pairs() {
    let x = [1.0, 2.0, 3.0];
    assert_eq!(
        wilcoxon(&x, &[1.0, 2.0]),
        Err(StatsError::LengthMismatch { x: 3, y: 2 })
    );
    assert_eq!(wilcoxon(&[], &[]), Err(StatsError::Empty { sample: 0 }));
    assert_eq!(wilcoxon(&x, &x), Err(StatsError::AllZeroDifferences));
    for bad in BAD {
        let r = wilcoxon(&x, &[0.0, bad, 1.0]);
        assert!(
            matches!(
                r,
                Err(StatsError::NonFinite {
                    sample: 1,
                    index: 1,
                    ..
                })
            ),
            "{r:?}"
        );
    }
    // Finite values whose difference overflows.
    let r = wilcoxon_with(&[1e308, 1.0], &[-1e308, 0.0], WilcoxonMethod::Asymptotic);
    assert!(
        matches!(r, Err(StatsError::NonFinite { index: 0, .. })),
        "{r:?}"
    );
}

#[test]
fn kruskal_and_dunn_reject_bad_groups() {
    let a: &[f64] = &[1.0, 2.0];
    type Test = fn(&[&[f64]]) -> Result<(), StatsError>;
    let tests: [(&str, Test); 2] = [
        ("kruskal", |g| kruskal(g).map(|_| ())),
        ("dunn", |g| dunn(g).map(|_| ())),
    ];
    for (name, test) in tests {
        assert_eq!(
            test(&[a]),
            Err(StatsError::TooFewGroups {
                test: name,
                need: 2,
                got: 1
            })
        );
        assert_eq!(test(&[a, &[]]), Err(StatsError::Empty { sample: 1 }));
        assert_eq!(
            test(&[&[4.0, 4.0], &[4.0]]),
            Err(StatsError::Constant { test: name })
        );
        for bad in BAD {
            let r = test(&[a, &[3.0, bad]]);
            assert!(
                matches!(
                    r,
                    Err(StatsError::NonFinite {
                        sample: 1,
                        index: 1,
                        ..
                    })
                ),
                "{name} {r:?}"
            );
        }
    }
}

#[test]
fn errors_read_as_sentences() {
    let e = StatsError::NonFinite {
        sample: 1,
        index: 4,
        value: f64::NAN,
    };
    assert_eq!(
        e.to_string(),
        "sample 1, value 4: NaN is not a finite number"
    );
    let e = StatsError::TooFew {
        test: "shapiro",
        need: 3,
        got: 2,
    };
    assert_eq!(e.to_string(), "shapiro needs at least 3 values, got 2");
}
