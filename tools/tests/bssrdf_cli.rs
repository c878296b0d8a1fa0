//! `lucent bssrdf`: the CSV output reproduces the potato table of METHOD.md section 4 (red
//! channel), and bad input fails cleanly with a message naming what was expected.

use std::process::{Command, Output};

fn lucent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lucent"))
        .arg("bssrdf")
        .args(args)
        .output()
        .expect("the lucent binary runs")
}

/// Parses `distance_mm,r,g,b` rows into (distance, red).
fn red_column(out: &Output) -> Vec<(f64, f64)> {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout.clone()).expect("UTF-8 output");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("distance_mm,r,g,b"));
    lines
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|v| v.parse().expect("a number")).collect();
            assert_eq!(f.len(), 4, "{l}");
            (f[0], f[1])
        })
        .collect()
}

fn assert_table(got: &[(f64, f64)], want: &[(f64, f64)]) {
    assert_eq!(got.len(), want.len());
    for ((d, v), (wd, wv)) in got.iter().zip(want) {
        assert_eq!(d, wd);
        assert!(
            ((v - wv) / wv).abs() < 1e-5,
            "at {d} mm: {v:e}, expected {wv:e}"
        );
    }
}

#[test]
fn csv_reproduces_the_method_table() {
    let distances = "--distances=-2,-1,-0.5,0.5,1,2";
    let at45 = red_column(&lucent(&[
        "potato",
        "--incidence",
        "45",
        "--format",
        "csv",
        distances,
    ]));
    assert_table(
        &at45,
        &[
            (-2.0, 2.437222e-3),
            (-1.0, 7.457789e-3),
            (-0.5, 2.172302e-2),
            (0.5, 3.152060e-2),
            (1.0, 1.309840e-2),
            (2.0, 4.680144e-3),
        ],
    );
    let normal = red_column(&lucent(&[
        "potato",
        "--format",
        "csv",
        "--distances=0.5,1,2",
    ]));
    assert_table(
        &normal,
        &[(0.5, 2.237964e-2), (1.0, 9.567225e-3), (2.0, 3.558839e-3)],
    );
    let standard = red_column(&lucent(&[
        "potato",
        "--model",
        "standard",
        "--format",
        "csv",
        "--distances=0.5,1,2",
    ]));
    assert_table(
        &standard,
        &[(0.5, 1.044728e-2), (1.0, 7.100218e-3), (2.0, 2.865524e-3)],
    );
}

#[test]
fn bad_input_is_refused_with_a_reason() {
    let cases: [(&[&str], &str); 4] = [
        (&["potatoe"], "known presets: apple"),
        (&["potato", "--incidence", "95"], "--incidence 95"),
        (
            &["--sigma-a", "0.1,-1,0.1", "--sigma-s", "1,1,1"],
            "sigma_a[1]",
        ),
        (
            &[
                "--sigma-a",
                "0.1,0.1,0.1",
                "--sigma-s",
                "1,1,1",
                "--eta",
                "0",
            ],
            "eta",
        ),
    ];
    for (args, expected) in cases {
        let out = lucent(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

#[test]
fn plot_is_written() {
    let dir = std::env::temp_dir().join(format!("lucent-bssrdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let path = dir.join("merlot.png");
    // Merlot: near-zero scattering, exact zeros in the standard dipole's green and blue.
    let out = lucent(&[
        "merlot",
        "--model",
        "both",
        "--plot",
        path.to_str().expect("UTF-8 path"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&path).expect("the plot exists");
    assert_eq!(&bytes[1..4], b"PNG");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A name ending in .svg gives SVG documents: the profile, and with `--monte-carlo` the
/// comparison and its `_error` figure beside it; another extension is refused before any work.
#[test]
fn svg_plots_are_written_and_other_extensions_refused() {
    let dir = std::env::temp_dir().join(format!("lucent-bssrdf-svg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let svg = |name: &str| {
        let text = std::fs::read_to_string(dir.join(name)).expect("the plot exists");
        assert!(
            text.starts_with("<svg"),
            "{name}: {}",
            &text[..40.min(text.len())]
        );
        text
    };
    let profile = dir.join("potato.svg");
    let out = lucent(&["potato", "--plot", profile.to_str().expect("UTF-8 path")]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = svg("potato.svg");
    assert!(text.contains("potato: diffusion profile S_d"), "no title");
    assert!(
        text.contains("distance from the point of incidence (mm)"),
        "no axis description"
    );
    assert!(text.contains("standard dipole"), "no legend");

    let mc = dir.join("mc.svg");
    let out = lucent(&[
        "potato",
        "--monte-carlo",
        "20000",
        "--plot",
        mc.to_str().expect("UTF-8 path"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(svg("mc.svg").contains("Monte Carlo, 1 standard error"));
    assert!(svg("mc_error.svg").contains("relative error (%)"));

    let jpg = dir.join("potato.jpg");
    let out = lucent(&["potato", "--plot", jpg.to_str().expect("UTF-8 path")]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("expected a .png or .svg file name"),
        "{stderr}"
    );
    assert!(!jpg.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The energy audit prints each model beside the photon simulation and names the closest, and
/// `lucent check` warns about the scene's model with the same figures.
#[test]
fn energy_audit_prints_models_beside_monte_carlo_and_check_warns() {
    let out = lucent(&["ketchup", "--energy", "4096"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("closest model: tabulated"), "{text}");
    let green = text
        .lines()
        .find(|l| l.starts_with("| G |"))
        .expect("a green row");
    let column = |k: usize| -> f64 {
        green
            .split('|')
            .nth(k)
            .expect("a ratio column")
            .trim()
            .parse()
            .expect("a number")
    };
    assert!(column(6) > 10.0, "directional / MC: {green}");
    assert!((column(8) - 1.0).abs() < 0.1, "tabulated / MC: {green}");
    assert!(!lucent(&["potato", "--energy", "10"]).status.success());
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../content/scenes/sphere_potato.ron"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_lucent"))
        .args(["check", scene])
        .output()
        .expect("the lucent binary runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("warning: object \"sphere\": the directional dipole returns")
            && text.contains("closest model is tabulated"),
        "{text}"
    );
}
