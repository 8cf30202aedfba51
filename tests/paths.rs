//! The path builders of `asymbot::plan::path`: x, x′ and x″ continuous where segments and
//! blends meet, the peak curvature 1/radius, x′ and x″ the derivatives of x, the grid's
//! counts and share, the errors for sharp turns, blends that do not fit and coarse grids, and
//! the check of a path against a mechanism.
//! (tests/test_paths.py checks that the grids are those of Python's `asymbot.paths`.)

use asymbot::plan::path::{
    adept_cycle, polyline, Axis, Path, PathPoint, Piece, Stroke, BLEND_SHARE, CHECK_SPACING, MAX_TURN,
};
use asymbot::plan::MarginLimits;
use asymbot::{Error, ErrorCode, Mechanism, Params};
use nalgebra::Vector3;

fn corners() -> Vec<Vector3<f64>> {
    [[0.0, 0.0, 0.3], [0.0, 0.0, 0.27], [0.2, 0.0, 0.27], [0.25, 0.08, 0.3], [0.1, 0.1, 0.33]]
        .map(Vector3::from)
        .to_vec()
}

fn curvature(p: &PathPoint) -> f64 {
    p.xp.cross(&p.xpp).norm() / p.xp.norm().powi(3)
}

fn cycle() -> Path {
    adept_cycle(Vector3::new(-0.1525, 0.0, 0.32), Axis::X1, 0.025, 0.305, 0.01).unwrap()
}

#[test]
fn a_stroke_is_continuous_to_the_second_derivative_at_every_joint() {
    for radius in [0.004, 0.01] {
        let st = Stroke::new(&corners(), radius).unwrap();
        let pieces = st.pieces();
        // segment, blend, segment, ...: the three corners blended
        assert_eq!(pieces.len(), 7);
        assert_eq!(st.blends().count(), 3);
        for pair in pieces.windows(2) {
            let s = pair[0].span().1;
            assert_eq!(s, pair[1].span().0);
            let (a, b) = (pair[0].evaluate(s), pair[1].evaluate(s));
            assert!((a.x - b.x).amax() < 1e-15, "x at {s}: {} {}", a.x, b.x);
            assert!((a.xp - b.xp).amax() < 1e-12, "x' at {s}: {} {}", a.xp, b.xp);
            assert!((a.xpp - b.xpp).amax() < 1e-8 / radius, "x'' at {s}: {} {}", a.xpp, b.xpp);
            // a segment has no curvature, so neither has a blend's end
            assert!(a.xpp.amax() < 1e-8 / radius && b.xpp.amax() < 1e-8 / radius);
        }
        // the stroke starts and ends at its waypoints, at unit speed along its segments
        let ends = [st.evaluate(0.0), st.evaluate(st.length())];
        assert!((ends[0].x - corners()[0]).amax() < 1e-15 && (ends[1].x - corners()[4]).amax() < 1e-15);
        for p in pieces.iter().filter(|p| !p.is_blend()) {
            let (s0, s1) = p.span();
            let q = st.evaluate(0.5 * (s0 + s1));
            assert!((q.xp.norm() - 1.0).abs() < 1e-15 && q.xpp == Vector3::zeros());
        }
    }
}

#[test]
fn x_prime_and_x_second_are_the_derivatives_of_x() {
    let st = Stroke::new(&corners(), 0.01).unwrap();
    let h = 1e-5;
    for (s0, s1) in st.blends() {
        for k in 1..10 {
            let s = s0 + (s1 - s0) * k as f64 / 10.0;
            let (before, at, after) = (st.evaluate(s - h), st.evaluate(s), st.evaluate(s + h));
            let xp = (after.x - before.x) / (2.0 * h);
            let xpp = (after.xp - before.xp) / (2.0 * h);
            assert!((xp - at.xp).amax() < 1e-6, "{s}: {xp} {}", at.xp);
            assert!((xpp - at.xpp).amax() < 1e-3 * at.xpp.amax(), "{s}: {xpp} {}", at.xpp);
        }
    }
}

/// The blend's peak curvature is 1/radius (its shape has the least peak curvature, its
/// setback scales it), at 30°, 90° and 135°; |x′| stays near 1 (s is close to arc length).
#[test]
fn the_radius_is_the_smallest_radius_of_curvature() {
    for turn in [30f64, 90.0, 135.0] {
        let a = turn.to_radians();
        let points = [
            Vector3::new(0.0, 0.0, 0.3),
            Vector3::new(0.1, 0.0, 0.3),
            Vector3::new(0.1 + 0.1 * a.cos(), 0.1 * a.sin(), 0.3),
        ];
        let st = Stroke::new(&points, 0.01).unwrap();
        let (s0, s1) = st.blends().next().unwrap();
        let (mut peak, mut slowest, mut fastest) = (0.0f64, f64::INFINITY, 0.0f64);
        for k in 0..=20000 {
            let p = st.evaluate(s0 + (s1 - s0) * k as f64 / 20000.0);
            peak = peak.max(curvature(&p));
            slowest = slowest.min(p.xp.norm());
            fastest = fastest.max(p.xp.norm());
        }
        assert!((peak - 100.0).abs() < 1e-6 * 100.0, "{turn}: {peak}");
        assert!(0.85 < slowest && fastest < 1.25, "{turn}: {slowest} {fastest}");
    }
}

#[test]
fn the_adept_cycle_goes_up_across_down_and_back() {
    let at = Vector3::new(-0.1525, 0.0, 0.32);
    let p = cycle();
    let [there, back] = p.strokes() else { panic!("two strokes") };
    let expect = [
        at,
        at + Vector3::new(0.0, 0.0, -0.025),
        at + Vector3::new(0.305, 0.0, -0.025),
        at + Vector3::new(0.305, 0.0, 0.0),
    ];
    assert_eq!(there.points(), expect);
    assert!(back.points().iter().rev().eq(expect.iter()));
    assert_eq!((p.starts(), p.length()), (&[0.0, there.length()][..], there.length() + back.length()));
    // it leaves upwards (x3 decreasing: towards the base) and comes back down, at rest in between
    let (start, end) = (p.evaluate(0.0, 0).unwrap(), p.evaluate(p.length(), 1).unwrap());
    assert_eq!((start.x, end.x), (at, at));
    assert_eq!((start.xp, end.xp), (Vector3::new(0.0, 0.0, -1.0), Vector3::new(0.0, 0.0, 1.0)));
    assert_eq!((p.stroke_at(0.0), p.stroke_at(there.length()), p.stroke_at(1e3)), (0, 1, 1));
    // shorter than the polyline (0.71 m) by what the four corners cut, longer than its s
    let arc = p.arc_length();
    assert!(0.68 < arc && arc < 0.71 && arc > p.length(), "{arc}");
    let along_x2 = adept_cycle(Vector3::new(0.0, -0.1525, 0.32), Axis::X2, 0.025, 0.305, 0.01).unwrap();
    assert_eq!(along_x2.strokes()[0].points()[2], Vector3::new(0.0, 0.1525, 0.295));
    // sharp corners: a stop at each, one stroke per segment
    let sharp = adept_cycle(at, Axis::X1, 0.025, 0.305, 0.0).unwrap();
    assert_eq!(sharp.strokes().len(), 6);
    assert!(sharp.strokes().iter().all(|s| s.radius() == 0.0 && s.blends().count() == 0));
}

#[test]
fn a_straight_segment_has_its_length_and_a_translated_path_moves() {
    let line = polyline(&[Vector3::new(0.0, 0.0, 0.3), Vector3::new(0.1, 0.05, 0.3)], 0.0).unwrap();
    assert!((line.arc_length() - 0.1f64.hypot(0.05)).abs() < 1e-15);
    let p = cycle();
    let offset = Vector3::new(0.01, -0.02, 0.0);
    let moved = p.translated(&offset);
    for k in 0..=76 {
        let s = p.length() * k as f64 / 76.0;
        let (a, b) = (p.evaluate(s, p.stroke_at(s)).unwrap(), moved.evaluate(s, p.stroke_at(s)).unwrap());
        assert!((b.x - a.x - offset).amax() < 1e-14 && (b.xp - a.xp).amax() < 1e-12 && (b.xpp - a.xpp).amax() < 1e-9);
    }
    assert!(matches!(p.evaluate(f64::NAN, 0), Err(Error::InvalidParameter { name: "s", .. })));
    assert!(matches!(p.evaluate(0.0, 2), Err(Error::InvalidParameter { name: "stroke", .. })));
}

#[test]
fn the_grid_puts_half_its_intervals_on_the_blends() {
    let p = cycle();
    let g = p.grid(1000, BLEND_SHARE).unwrap();
    assert_eq!((g.len(), g.pieces()), (1000, &[500, 500][..]));
    let s = g.s();
    // each stroke starts and ends on a grid point, the reversal twice (once a stroke)
    assert_eq!((s[0], s[499], s[500], s[999]), (0.0, p.starts()[1], p.starts()[1], p.length()));
    assert!(g.stroke()[..500].iter().all(|k| *k == 0) && g.stroke()[500..].iter().all(|k| *k == 1));
    let mut on_blends = 0;
    for i in 0..999 {
        let k = g.stroke()[i];
        let mid = 0.5 * (s[i] + s[i + 1]) - p.starts()[k];
        if g.stroke()[i + 1] == k && p.strokes()[k].blends().any(|(b0, b1)| mid > b0 && mid < b1) {
            on_blends += 1;
        }
    }
    assert!((on_blends as f64 / 998.0 - BLEND_SHARE).abs() < 0.01, "{on_blends}");
    // every piece's points are evenly spaced, x on the path
    for i in (0..1000).step_by(37) {
        let q = p.evaluate(s[i], g.stroke()[i]).unwrap();
        assert!((q.x - Vector3::from_column_slice(&g.x()[3 * i..3 * i + 3])).amax() < 1e-14);
    }
    // with no share, one interval a blend, the segments evenly spaced
    let bare = p.grid(1000, 0.0).unwrap();
    let mut lengths: Vec<f64> = bare.s().windows(2).map(|w| w[1] - w[0]).filter(|h| *h > 0.0).collect();
    lengths.sort_by(f64::total_cmp);
    assert!(lengths[..994].iter().all(|h| (h / lengths[0] - 1.0).abs() < 0.05), "{:?}", &lengths[990..]);
    assert!(lengths[994..].iter().all(|h| (h - 0.01776).abs() < 1e-5), "{:?}", &lengths[990..]);
    let task = g.task_path();
    assert_eq!((task.len(), task.pieces, task.sd_cap.len()), (1000, &[500, 500][..], 0));
}

#[test]
fn a_grid_too_coarse_for_the_corners_is_refused_with_the_grid_that_would_do() {
    let p = cycle();
    p.check_grid(&p.grid(1000, BLEND_SHARE).unwrap()).unwrap();
    let err = p.check_grid(&p.grid(200, BLEND_SHARE).unwrap()).unwrap_err();
    let Error::GridTooCoarse { need, intervals, min: 48, .. } = err else { panic!("{err:?}") };
    assert!(intervals < 48.0 && err.to_string().contains("too coarse for the corner radius 0.01 m"), "{err}");
    p.check_grid(&p.grid(need, BLEND_SHARE).unwrap()).unwrap();
    assert!(p.check_grid(&p.grid(need - 1, BLEND_SHARE).unwrap()).is_err());
    // an interval per segment and blend at least (5 pieces and a stroke end each), a share below 1
    assert_eq!(p.grid(11, BLEND_SHARE).unwrap_err(), Error::GridTooSmall { points: 11, least: 12 });
    assert!(p.grid(12, BLEND_SHARE).is_ok());
    for share in [1.0, -0.1, f64::NAN] {
        assert!(matches!(p.grid(1000, share), Err(Error::InvalidParameter { name: "blend_share", .. })));
    }
}

#[test]
fn sharp_turns_blends_that_do_not_fit_and_bad_waypoints_are_refused() {
    let reversal = [Vector3::new(0.0, 0.0, 0.3), Vector3::new(0.1, 0.0, 0.3), Vector3::new(0.0, 0.001, 0.3)];
    let err = Stroke::new(&reversal, 0.001).unwrap_err();
    let Error::SharpTurn { index: 1, turn, max, .. } = err else { panic!("{err:?}") };
    assert!(turn > MAX_TURN && max == MAX_TURN && err.to_string().contains("split it into strokes"), "{err}");
    assert_eq!(err.code(), ErrorCode::InvalidParameter);
    // a turn just within the limit is blended
    let a = MAX_TURN - 1e-3;
    let within = [reversal[0], reversal[1], reversal[1] + Vector3::new(a.cos(), a.sin(), 0.0) * 0.1];
    assert_eq!(Stroke::new(&within, 0.001).unwrap().blends().count(), 1);
    // the 25 mm rise cannot take two blends of radius 30 mm (a 90° corner's setback is 1.17 r)
    let at = Vector3::new(-0.1525, 0.0, 0.32);
    match adept_cycle(at, Axis::X1, 0.025, 0.305, 0.03) {
        Err(e @ Error::BlendTooLong { segment: 0, need, length, .. }) => {
            assert!((need / 0.03 - 1.1708).abs() < 1e-4 && (length - 0.025).abs() < 1e-15, "{e}");
            assert!(e.to_string().contains("smaller radius"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    // collinear waypoints need no blend; coinciding ones, too few or non-finite ones are refused
    let collinear = [Vector3::new(0.0, 0.0, 0.3), Vector3::new(0.05, 0.0, 0.3), Vector3::new(0.1, 0.0, 0.3)];
    let st = Stroke::new(&collinear, 0.01).unwrap();
    assert!(st.blends().count() == 0 && matches!(st.pieces(), [Piece::Segment { .. }, Piece::Segment { .. }]));
    let twice = [Vector3::new(0.0, 0.0, 0.3), Vector3::new(0.0, 0.0, 0.3)];
    for radius in [0.0, 0.01] {
        assert!(matches!(polyline(&twice, radius), Err(Error::CoincidentWaypoints { index: 0, .. })));
    }
    assert_eq!(polyline(&twice[..1], 0.0).unwrap_err(), Error::TooFewWaypoints { count: 1 });
    let nan = [Vector3::new(0.0, f64::NAN, 0.3), Vector3::new(0.1, 0.0, 0.3)];
    assert!(matches!(polyline(&nan, 0.0), Err(Error::InvalidParameter { name: "waypoints", .. })));
    for radius in [-0.01, f64::NAN, f64::INFINITY] {
        assert!(matches!(polyline(&collinear, radius), Err(Error::InvalidParameter { name: "radius", .. })));
    }
    assert!(matches!(adept_cycle(at, Axis::X1, 0.0, 0.305, 0.01), Err(Error::InvalidParameter { name: "height", .. })));
    assert!(matches!(
        adept_cycle(at, Axis::X1, 0.025, f64::INFINITY, 0.01),
        Err(Error::InvalidParameter { name: "length", .. })
    ));
    assert!(matches!(
        adept_cycle(Vector3::new(0.0, f64::NAN, 0.3), Axis::X1, 0.025, 0.305, 0.01),
        Err(Error::NonFinite { argument: "at", component: 1, .. })
    ));
    // strokes must join
    let far = Stroke::new(&[Vector3::new(0.0, 0.0, 0.31), Vector3::new(0.0, 0.0, 0.29)], 0.01).unwrap();
    let strokes = vec![cycle().strokes()[0].clone(), far];
    assert!(matches!(Path::new(strokes), Err(Error::StrokeGap { stroke: 1, .. })));
    assert!(matches!(Path::new(Vec::new()), Err(Error::InvalidParameter { name: "strokes", .. })));
}

/// The check samples the path every 0.25 mm and names the first sample out of the working
/// mode before any too near a singularity: the cycle centred on x1 = 0 reaches x1 = 0.305 m,
/// beyond a2, and is refused where the left arm can no longer reach x3 = 0.295 m, though the
/// stretching arm's margin fails earlier; a demanding det Jx margin refuses the Table 1
/// cycle as it rises.
#[test]
fn the_check_names_the_first_sample_out_of_the_working_mode_then_the_first_too_near_a_singularity() {
    let mech = Mechanism::new(Params::paper());
    let margins = MarginLimits::default();
    assert_eq!(cycle().check(&mech, &margins, CHECK_SPACING), Ok(()));
    let centred = adept_cycle(Vector3::new(0.0, 0.0, 0.32), Axis::X1, 0.025, 0.305, 0.01).unwrap();
    let err = centred.check(&mech, &margins, CHECK_SPACING).unwrap_err();
    let at = err.grid_point().unwrap();
    assert_eq!(err.code(), ErrorCode::OutOfReach, "{err}");
    assert!(at.index == 1192 && (at.s - 0.297947).abs() < 1e-6 && (at.x[0] - 0.278603).abs() < 1e-6, "{err}");
    // numpy's linspace, as Python's check sampled
    assert_eq!(at.s, at.index as f64 * (centred.length() / (centred.length() / CHECK_SPACING).ceil()));
    let strict = MarginLimits::new(0.7, 0.05, 0.3).unwrap();
    let err = cycle().check(&mech, &strict, CHECK_SPACING).unwrap_err();
    assert_eq!(err.code(), ErrorCode::SingularJx, "{err}");
    assert!(err.to_string().ends_with("det Jx / a2^2| = 0.699873 < tol = 0.7"), "{err}");
    assert_eq!(err.grid_point().unwrap().index, 16);
    for spacing in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            cycle().check(&mech, &margins, spacing),
            Err(Error::InvalidParameter { name: "spacing", .. })
        ));
    }
}
