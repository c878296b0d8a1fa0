//! The CSV and JSON files of `lucent bench --csv` and `--json`: one serde row per
//! measurement, with the column names and keys their readers use.

use super::super::measure::Measurement;
use super::super::speedup::Speedup;
use super::super::stats::Summary;
use super::super::thesis;
use super::{Results, mib, targets, thesis_ms};
use lucent_engine::gpu::memory::MemoryReport;
use lucent_engine::gpu::timing::{Pass, PerPass};
use serde::{Serialize, Serializer};

/// A number of the CSV file: four decimals, an empty cell where there is none (a pass that did
/// not run or was not timed).
#[derive(Debug, Clone, Copy)]
struct Cell(Option<f64>);

impl Serialize for Cell {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0 {
            Some(v) => s.serialize_str(&format!("{v:.4}")),
            None => s.serialize_none(),
        }
    }
}

/// What was measured: the sweep, the model and the settings (the first columns of the CSV file
/// and the first keys of each measurement in the JSON file).
#[derive(Serialize)]
struct Key {
    sweep: &'static str,
    model: &'static str,
    mesh: &'static str,
    triangles: usize,
    n: u32,
    ws: u32,
    k: u32,
    wl: u32,
}

impl Key {
    fn of(m: &Measurement) -> Key {
        let s = &m.setup;
        Key {
            sweep: m.sweep.name(),
            model: m.class,
            mesh: m.mesh,
            triangles: m.triangles,
            n: s.n,
            ws: s.ws,
            k: s.k,
            wl: s.wl,
        }
    }
}

/// The rest of a CSV row after its [`Key`]: the image size, the times (steady-state passes as
/// median, and spread where the pass runs every frame), the memory and the thesis's figure.
#[derive(Serialize)]
struct CsvRow {
    width: u32,
    height: u32,
    first_wall_ms: Cell,
    first_light_maps_ms: Cell,
    first_radiance_geometry_ms: Cell,
    first_accumulate_ms: Cell,
    first_combine_ms: Cell,
    steady_wall_median_ms: Cell,
    steady_wall_min_ms: Cell,
    steady_wall_max_ms: Cell,
    steady_light_maps_ms: Cell,
    steady_radiance_geometry_ms: Cell,
    steady_accumulate_median_ms: Cell,
    steady_accumulate_min_ms: Cell,
    steady_accumulate_max_ms: Cell,
    steady_combine_median_ms: Cell,
    steady_combine_min_ms: Cell,
    steady_combine_max_ms: Cell,
    frames: usize,
    maps_mib: Cell,
    total_mib: Cell,
    thesis_ms: Cell,
    uncovered_fraction: Cell,
}

impl CsvRow {
    fn of(m: &Measurement) -> CsvRow {
        let s = &m.setup;
        let (fp, sp) = (&m.first_passes, &m.steady_passes);
        let of = |pass: Pass, f: fn(&Summary) -> f64| Cell(sp[pass].as_ref().map(f));
        CsvRow {
            width: s.size.0,
            height: s.size.1,
            first_wall_ms: Cell(Some(m.first_wall_ms)),
            first_light_maps_ms: Cell(fp[Pass::LightMaps]),
            first_radiance_geometry_ms: Cell(fp[Pass::RadianceGeometry]),
            first_accumulate_ms: Cell(fp[Pass::Accumulate]),
            first_combine_ms: Cell(fp[Pass::Combine]),
            steady_wall_median_ms: Cell(Some(m.steady_wall.median)),
            steady_wall_min_ms: Cell(Some(m.steady_wall.min)),
            steady_wall_max_ms: Cell(Some(m.steady_wall.max)),
            steady_light_maps_ms: of(Pass::LightMaps, |s| s.median),
            steady_radiance_geometry_ms: of(Pass::RadianceGeometry, |s| s.median),
            steady_accumulate_median_ms: of(Pass::Accumulate, |s| s.median),
            steady_accumulate_min_ms: of(Pass::Accumulate, |s| s.min),
            steady_accumulate_max_ms: of(Pass::Accumulate, |s| s.max),
            steady_combine_median_ms: of(Pass::Combine, |s| s.median),
            steady_combine_min_ms: of(Pass::Combine, |s| s.min),
            steady_combine_max_ms: of(Pass::Combine, |s| s.max),
            frames: m.frames,
            maps_mib: Cell(Some(mib(m.memory.maps() as f64))),
            total_mib: Cell(Some(mib(m.memory.total() as f64))),
            thesis_ms: Cell(thesis_ms(m)),
            uncovered_fraction: Cell(m.coverage.map(|c| c.uncovered_fraction())),
        }
    }
}

/// One CSV row per measurement, under a header line of the column names.
pub fn csv(r: &Results) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for m in &r.measurements {
        w.serialize((Key::of(m), CsvRow::of(m)))?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

#[derive(Serialize)]
struct AllocationJson<'a> {
    category: String,
    label: &'a str,
    bytes: u64,
}

#[derive(Serialize)]
struct MemoryJson<'a> {
    maps_bytes: u64,
    total_bytes: u64,
    allocations: Vec<AllocationJson<'a>>,
}

impl MemoryJson<'_> {
    fn of(m: &MemoryReport) -> MemoryJson<'_> {
        MemoryJson {
            maps_bytes: m.maps(),
            total_bytes: m.total(),
            allocations: m
                .allocations
                .iter()
                .map(|a| AllocationJson {
                    category: format!("{:?}", a.category),
                    label: &a.label,
                    bytes: a.bytes,
                })
                .collect(),
        }
    }
}

#[derive(Serialize)]
struct MeasurementJson<'a> {
    #[serde(flatten)]
    key: Key,
    size: [u32; 2],
    first_wall_ms: f64,
    first_passes_ms: [Option<f64>; Pass::COUNT],
    steady_wall_ms: Summary,
    steady_passes_ms: [Option<Summary>; Pass::COUNT],
    frames: usize,
    thesis_ms: Option<f64>,
    uncovered_fraction: Option<f64>,
    memory: MemoryJson<'a>,
}

#[derive(Serialize)]
struct MemoryTargetJson<'a> {
    k: u32,
    ws: u32,
    wl: u32,
    report: MemoryJson<'a>,
    thesis_formula_bytes: f64,
}

/// A point of a convergence curve: (frames or spp, seconds, mean FLIP).
type CurvePoint = (u32, f64, f64);

#[derive(Serialize)]
struct SpeedupJson {
    truth_spp: u32,
    truth_seconds: f64,
    cpu_evaluations_per_second: f64,
    bare_evaluations_per_second: f64,
    evaluation_ratio: f64,
    realtime: Vec<CurvePoint>,
    reference: Vec<CurvePoint>,
    final_flip: f64,
    converged_frames: u32,
    converged_seconds: f64,
    reference_seconds: f64,
    bound: String,
    ratio: f64,
}

impl SpeedupJson {
    fn of(sp: &Speedup) -> SpeedupJson {
        let curve = |c: &[(u32, f64, f32)]| c.iter().map(|&(n, t, e)| (n, t, e as f64)).collect();
        SpeedupJson {
            truth_spp: sp.truth_spp,
            truth_seconds: sp.truth_seconds,
            cpu_evaluations_per_second: sp.cpu_evaluations_per_second,
            bare_evaluations_per_second: sp.bare_evaluations_per_second,
            evaluation_ratio: sp.evaluation_ratio(),
            realtime: curve(&sp.realtime),
            reference: curve(&sp.reference),
            final_flip: sp.final_flip as f64,
            converged_frames: sp.converged_frames,
            converged_seconds: sp.converged_seconds,
            reference_seconds: sp.reference_seconds,
            bound: format!("{:?}", sp.bound),
            ratio: sp.ratio(),
        }
    }
}

/// The JSON report; non-finite numbers come out as `null`.
#[derive(Serialize)]
struct ResultsJson<'a> {
    preset: &'a str,
    adapter: &'a str,
    timestamps: bool,
    release: bool,
    passes: [&'static str; Pass::COUNT],
    seconds: f64,
    measurements: Vec<MeasurementJson<'a>>,
    memory: Option<MemoryTargetJson<'a>>,
    speedup: Option<SpeedupJson>,
    targets: Vec<String>,
}

/// Per-pass values as a JSON array, in the order of the report's `passes`.
fn in_pass_order<T: Copy>(v: &PerPass<T>) -> [T; Pass::COUNT] {
    Pass::ALL.map(|pass| v[pass])
}

/// The whole run as one JSON object, on one line.
pub fn json(r: &Results) -> anyhow::Result<String> {
    let measurements = r
        .measurements
        .iter()
        .map(|m| MeasurementJson {
            key: Key::of(m),
            size: [m.setup.size.0, m.setup.size.1],
            first_wall_ms: m.first_wall_ms,
            first_passes_ms: in_pass_order(&m.first_passes),
            steady_wall_ms: m.steady_wall,
            steady_passes_ms: in_pass_order(&m.steady_passes),
            frames: m.frames,
            thesis_ms: thesis_ms(m),
            uncovered_fraction: m.coverage.map(|c| c.uncovered_fraction()),
            memory: MemoryJson::of(&m.memory),
        })
        .collect();
    let report = ResultsJson {
        preset: &r.preset,
        adapter: &r.adapter,
        timestamps: r.timestamps,
        release: r.release,
        passes: Pass::ALL.map(Pass::name),
        seconds: r.seconds,
        measurements,
        memory: r.memory.as_ref().map(|(s, m)| MemoryTargetJson {
            k: s.k,
            ws: s.ws,
            wl: s.wl,
            report: MemoryJson::of(m),
            thesis_formula_bytes: thesis::memory_bytes(s.k, s.ws, 1, s.wl),
        }),
        speedup: r.speedup.as_ref().map(|(_, sp)| SpeedupJson::of(sp)),
        targets: targets(r),
    };
    let mut text = serde_json::to_string(&report)?;
    text.push('\n');
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::super::tests::{measurement, results};
    use super::super::{markdown, targets};
    use super::*;
    use crate::bench::measure::Sweep;

    /// The columns consumers of `--csv` read, in order.
    const COLUMNS: &str = "sweep,model,mesh,triangles,n,ws,k,wl,width,height,first_wall_ms,first_light_maps_ms,first_radiance_geometry_ms,first_accumulate_ms,first_combine_ms,steady_wall_median_ms,steady_wall_min_ms,steady_wall_max_ms,steady_light_maps_ms,steady_radiance_geometry_ms,steady_accumulate_median_ms,steady_accumulate_min_ms,steady_accumulate_max_ms,steady_combine_median_ms,steady_combine_min_ms,steady_combine_max_ms,frames,maps_mib,total_mib,thesis_ms,uncovered_fraction";

    #[test]
    fn csv_has_the_documented_columns_and_empty_cells_for_untimed_passes() {
        let r = results(vec![
            measurement(Sweep::N, "10^4", 1, 1.0),
            measurement(Sweep::N, "10^4", 10, 2.0),
        ]);
        let text = csv(&r).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "{text}");
        assert_eq!(lines[0], COLUMNS);
        assert_eq!(
            lines[2],
            "N,10^4,m.obj,10,10,512,16,512,64,64,4.0000,1.0000,1.0000,2.0000,0.5000,2.0000,2.0000,\
             2.0000,,,2.0000,2.0000,2.0000,2.0000,2.0000,2.0000,3,0.0000,0.0000,5.3000,"
        );
        // A perfectly linear N sweep is reported as linear.
        assert!(
            targets(&r)
                .iter()
                .any(|t| t.contains("linear in N") && t.contains("met"))
        );
        assert!(markdown(&r).contains("| 10^4 | 10 | 10 | 4.00 |"));
    }

    #[test]
    fn csv_parses_back_to_the_measured_values_with_quoted_text() {
        let mut a = measurement(Sweep::Ws, "10^5", 50, 3.25);
        a.mesh = "a \"b\", c.obj";
        a.setup.ws = 256;
        let mut b = measurement(Sweep::K, "10^6", 50, 0.125);
        b.first_passes[Pass::RadianceGeometry] = None;
        let r = results(vec![a, b]);
        let text = csv(&r).unwrap();
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let header = reader.headers().unwrap().clone();
        let rows: Vec<csv::StringRecord> = reader.records().map(|row| row.unwrap()).collect();
        assert_eq!(rows.len(), 2);
        let cell = |row: usize, column: &str| {
            let i = header.iter().position(|h| h == column).unwrap();
            rows[row][i].to_string()
        };
        let number = |row: usize, column: &str| cell(row, column).parse::<f64>().unwrap();
        assert_eq!(cell(0, "mesh"), "a \"b\", c.obj");
        assert_eq!(cell(0, "sweep"), "W_s");
        assert_eq!(cell(0, "ws"), "256");
        assert_eq!(number(0, "first_wall_ms"), 6.5);
        assert_eq!(number(0, "steady_accumulate_median_ms"), 3.25);
        assert_eq!(number(1, "first_combine_ms"), 0.5);
        assert_eq!(number(1, "steady_combine_max_ms"), 0.125);
        assert_eq!(cell(1, "first_radiance_geometry_ms"), "");
        assert_eq!(cell(1, "steady_light_maps_ms"), "");
        assert_eq!(number(1, "frames"), 3.0);
    }

    #[test]
    fn json_escapes_text_and_writes_missing_or_non_finite_numbers_as_null() {
        let mut m = measurement(Sweep::K, "10^6", 50, 1.0);
        m.setup.k = 32;
        m.first_wall_ms = f64::NAN;
        let r = results(vec![m]);
        let v: serde_json::Value = serde_json::from_str(&json(&r).unwrap()).unwrap();
        assert_eq!(v["preset"], "t \"q\"\n");
        assert_eq!(v["passes"][2], "accumulate");
        assert!(v["memory"].is_null() && v["speedup"].is_null());
        let m = &v["measurements"][0];
        assert_eq!(m["sweep"], "K");
        assert_eq!(m["k"], 32);
        assert_eq!(m["size"], serde_json::json!([64, 64]));
        assert!(m["first_wall_ms"].is_null());
        assert_eq!(
            m["first_passes_ms"],
            serde_json::json!([1.0, 1.0, 1.0, 0.5])
        );
        assert!(m["steady_passes_ms"][0].is_null());
        assert_eq!(m["steady_passes_ms"][3]["median"], 1.0);
        assert_eq!(m["thesis_ms"], 363.5);
        assert!(m["uncovered_fraction"].is_null());
        assert_eq!(m["memory"]["total_bytes"], 0);
        assert!(v["targets"].as_array().is_some_and(|t| !t.is_empty()));
    }
}
