//! The generic SVG pictures: a workspace picture and a line chart with a ±std band, rendered to
//! text and written atomically; bad series are errors.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use reprise_sim::io::atomic;
use reprise_sim::plot::{self, Arm, Polyline, Series, Workspace};

#[test]
fn workspace_and_chart_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let ws = Workspace {
        title: "test".into(),
        reach: 1.1,
        arms: vec![Arm {
            strokes: vec![(vec![[0.0, 0.0], [0.2, 0.4], [0.1, 0.7]], 4)],
            base: [0.0, 0.0],
            color: [0, 0, 0],
        }],
        lines: vec![
            Polyline::new(vec![[0.0, 0.6], [0.1, 0.7]], [200, 0, 0]),
            Polyline::new(vec![[0.0, 0.6], [-0.1, 0.7]], [0, 0, 200]).dashed(),
        ],
        circles: vec![([0.0, 0.65], 0.04, [0, 0, 0])],
        labels: vec![([0.1, 0.7], "1".into(), [0, 0, 0])],
        view: None,
    };
    let p = dir.path().join("ws.svg");
    let svg = plot::workspace_svg(&[ws.clone(), ws], 2, (400, 300)).unwrap();
    atomic::write(&p, svg.as_bytes()).unwrap();
    assert!(std::fs::read_to_string(&p).unwrap().starts_with("<svg"));

    let s = Series {
        label: "mean".into(),
        color: [0, 100, 0],
        x: vec![0.0, 1.0, 2.0],
        mean: vec![3.0, 2.0, 1.5],
        std: Some(vec![0.5, 0.3, 0.1]),
        dashed: false,
    };
    let p = dir.path().join("chart.svg");
    let svg = plot::line_chart_svg(
        "curve",
        "iteration",
        "cost",
        std::slice::from_ref(&s),
        (500, 300),
    )
    .unwrap();
    atomic::write(&p, svg.as_bytes()).unwrap();
    assert!(std::fs::read_to_string(&p).unwrap().contains("<polygon"));
    // nothing but the two pictures: no temporary file left behind
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);

    let bad = Series {
        mean: vec![1.0],
        ..s.clone()
    };
    assert!(plot::line_chart_svg("", "", "", &[bad], (100, 100)).is_err());
    let nan = Series {
        mean: vec![1.0, f64::NAN, 2.0],
        ..s
    };
    let err = plot::line_chart_svg("", "", "", &[nan], (100, 100)).unwrap_err();
    assert!(err.to_string().contains("non-finite"), "{err}");
    let empty = plot::workspace_svg(&[], 1, (10, 10)).unwrap();
    assert!(
        atomic::write(
            std::path::Path::new("/nonexistent-reprise/x.svg"),
            empty.as_bytes()
        )
        .is_err()
    );
}
