//! `lucent bench`'s reports: the Markdown printed to stdout (the seed's figures beside ours,
//! scaling fits, memory, throughput, speed-up and the targets), and the CSV and JSON files.

use super::measure::{Measurement, Setup, Sweep};
use super::seed;
use super::speedup::{Bound, Speedup};
use super::stats::{Line, Summary, fit_line};
use lucent_engine::gpu::memory::{Category, MemoryReport};
use lucent_engine::gpu::timing::Pass;
use std::fmt::Write;

/// The memory target at K = 16, W_s = W_l = 512, one light (the issue's), in MiB.
pub const MEMORY_TARGET_MIB: f64 = 64.0;
/// The speed-up target at equal quality.
pub const SPEEDUP_TARGET: f64 = 1000.0;
/// R^2 above which a fit counts as linear.
pub const LINEAR_R2: f64 = 0.98;

/// Everything one `lucent bench` run measured.
pub struct Results {
    pub preset: String,
    pub adapter: String,
    pub timestamps: bool,
    pub release: bool,
    pub warmup: u32,
    pub measurements: Vec<Measurement>,
    /// The allocations at the memory target's settings.
    pub memory: Option<(Setup, MemoryReport)>,
    pub speedup: Option<(Setup, Speedup)>,
    pub seconds: f64,
}

const CATEGORIES: [(Category, &str); 5] = [
    (Category::LightMaps, "light maps"),
    (Category::RadianceGeometry, "radiance geometry"),
    (Category::Accumulation, "accumulation"),
    (Category::Camera, "camera targets"),
    (
        Category::Scene,
        "scene (meshes, tables, pattern, background)",
    ),
];

fn mib(bytes: f64) -> f64 {
    bytes / (1024.0 * 1024.0)
}

/// The seed's figure for a measurement, where the seed measured that model and value.
pub fn seed_ms(m: &Measurement) -> Option<f64> {
    let v = m.sweep.value(&m.setup);
    match m.sweep {
        Sweep::N => seed::lookup(seed::BY_N, &seed::N_VALUES, m.class, v),
        Sweep::Ws => seed::lookup(seed::BY_WS, &seed::WS_VALUES, m.class, v),
        Sweep::K => seed::lookup(seed::BY_K, &seed::K_VALUES, m.class, v),
    }
}

/// Whether a measurement used the seed's own settings for its table (only the varied parameter
/// differs from N = 50, K = 16, W_s = 512), so that its figure is directly comparable.
pub fn at_seed_settings(m: &Measurement) -> bool {
    let s = &m.setup;
    match m.sweep {
        Sweep::N => s.k == 16 && s.ws == 512,
        Sweep::Ws => s.k == 16 && s.n == 50,
        Sweep::K => s.n == 50 && s.ws == 512,
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.2}"))
}

fn spread(s: &Summary) -> String {
    format!("{:.2} [{:.2}, {:.2}]", s.median, s.min, s.max)
}

/// The x value a sweep's frame time is linear in: N, K, or W_s^2 (texels).
/// The uncovered percentage of a measurement's last frame, or "-" without counts.
fn uncovered(m: &Measurement) -> String {
    m.coverage.map_or("-".into(), |c| {
        format!("{:.3} %", 100.0 * c.uncovered_fraction())
    })
}

fn x_of(sweep: Sweep, s: &Setup) -> f64 {
    match sweep {
        Sweep::N => s.n as f64,
        Sweep::Ws => (s.ws as f64).powi(2),
        Sweep::K => s.k as f64,
    }
}

fn x_name(sweep: Sweep) -> &'static str {
    match sweep {
        Sweep::N => "N",
        Sweep::Ws => "W_s^2",
        Sweep::K => "K",
    }
}

/// The classes measured in a sweep, in order of first appearance.
fn classes(ms: &[&Measurement]) -> Vec<&'static str> {
    let mut c: Vec<&'static str> = Vec::new();
    for m in ms {
        if !c.contains(&m.class) {
            c.push(m.class);
        }
    }
    c
}

/// Fits of the steady-state and first-frame wall times of one model in one sweep.
pub fn fits(ms: &[&Measurement]) -> (Option<Line>, Option<Line>) {
    let pts = |f: &dyn Fn(&Measurement) -> f64| -> Vec<(f64, f64)> {
        ms.iter().map(|m| (x_of(m.sweep, &m.setup), f(m))).collect()
    };
    (
        fit_line(&pts(&|m| m.steady_wall.median)),
        fit_line(&pts(&|m| m.first_wall_ms)),
    )
}

fn line_text(l: Option<Line>, x: &str) -> String {
    match l {
        None => "-".into(),
        Some(l) => format!(
            "{:.4} ms per {x} + {:.2} ms, R^2 = {:.3} ({})",
            l.slope,
            l.intercept,
            l.r2,
            if l.r2 >= LINEAR_R2 {
                "linear"
            } else {
                "not linear"
            }
        ),
    }
}

/// The Markdown report.
pub fn markdown(r: &Results) -> String {
    let mut o = String::new();
    let w = &mut o;
    let _ = writeln!(w, "# lucent bench --preset {}\n", r.preset);
    let _ = writeln!(
        w,
        "Adapter: **{}**; GPU timestamps: {}; build: {}; {} warm-up frame(s) after the first; run took {:.0} s.\n",
        r.adapter,
        if r.timestamps {
            "yes"
        } else {
            "no (wall time only)"
        },
        if r.release {
            "release"
        } else {
            "dev (timings not representative)"
        },
        r.warmup,
        r.seconds
    );
    let _ = writeln!(
        w,
        "Times in ms. *first* = first frame (every map rendered: light maps, radiance geometry, accumulation, combination), wall clock to device idle. *steady* = later frames (accumulation + combination only; the maps are re-rendered only on change), median [min, max] of the measured frames. Pass times are GPU timestamps. *seed* = the seed's GTX 780 Ti figure (it re-rendered every map every frame, so it compares with *first*).\n"
    );
    for sweep in [Sweep::N, Sweep::Ws, Sweep::K] {
        let ms: Vec<&Measurement> = r.measurements.iter().filter(|m| m.sweep == sweep).collect();
        if ms.is_empty() {
            continue;
        }
        let s0 = ms[0].setup;
        let fixed = match sweep {
            Sweep::N => format!("K = {}, W_s = {}", s0.k, s0.ws),
            Sweep::Ws => format!("N = {}, K = {}", s0.n, s0.k),
            Sweep::K => format!("N = {}, W_s = {}", s0.n, s0.ws),
        };
        let _ = writeln!(
            w,
            "## Frame time by {} ({}, {fixed}, W_l = {}, {}x{} image, one directional light)\n",
            sweep.name(),
            sweep.material(),
            s0.wl,
            s0.size.0,
            s0.size.1
        );
        let _ = writeln!(
            w,
            "| model | triangles | {} | first | light maps | radiance geom. | accumulate | combine | steady | steady accumulate | steady combine | seed | uncovered |",
            sweep.name()
        );
        let _ = writeln!(
            w,
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        );
        for m in &ms {
            let seed = seed_ms(m).map_or("-".into(), |v| {
                if at_seed_settings(m) {
                    format!("{v:.1}")
                } else {
                    format!("({v:.1})")
                }
            });
            let _ = writeln!(
                w,
                "| {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {seed} | {} |",
                m.class,
                m.triangles,
                sweep.value(&m.setup),
                m.first_wall_ms,
                opt(m.first_passes[Pass::LightMaps]),
                opt(m.first_passes[Pass::RadianceGeometry]),
                opt(m.first_passes[Pass::Accumulate]),
                opt(m.first_passes[Pass::Combine]),
                spread(&m.steady_wall),
                m.steady_passes[Pass::Accumulate].map_or("-".into(), |s| spread(&s)),
                m.steady_passes[Pass::Combine].map_or("-".into(), |s| spread(&s)),
                uncovered(m),
            );
        }
        let _ = writeln!(w);
        let _ = writeln!(
            w,
            "Uncovered: the visible translucent pixels of the last frame that no radiance layer sees (holes), in percent.\n"
        );
        if ms.iter().any(|m| !at_seed_settings(m)) {
            let _ = writeln!(
                w,
                "Seed figures in parentheses were measured at the seed's settings (N = 50, K = 16, W_s = 512), not these.\n"
            );
        }
        let _ = writeln!(w, "Scaling in {} (least squares):\n", x_name(sweep));
        for class in classes(&ms) {
            let of: Vec<&Measurement> = ms.iter().copied().filter(|m| m.class == class).collect();
            let (steady, first) = fits(&of);
            let _ = writeln!(
                w,
                "- {class}: steady {}; first {}",
                line_text(steady, x_name(sweep)),
                line_text(first, x_name(sweep))
            );
        }
        let mut seed_fit = |table: &[(&str, Vec<f64>)], xs: &[f64]| {
            for (class, row) in table {
                let pts: Vec<(f64, f64)> = xs.iter().copied().zip(row.iter().copied()).collect();
                let _ = writeln!(
                    w,
                    "- seed {class}: {}",
                    line_text(fit_line(&pts), x_name(sweep))
                );
            }
        };
        let table: Vec<(&str, Vec<f64>)> = match sweep {
            Sweep::N => seed::BY_N.iter().map(|(c, v)| (*c, v.to_vec())).collect(),
            Sweep::Ws => seed::BY_WS.iter().map(|(c, v)| (*c, v.to_vec())).collect(),
            Sweep::K => seed::BY_K.iter().map(|(c, v)| (*c, v.to_vec())).collect(),
        };
        let xs: Vec<f64> = match sweep {
            Sweep::N => seed::N_VALUES.iter().map(|&v| v as f64).collect(),
            Sweep::Ws => seed::WS_VALUES
                .iter()
                .map(|&v| (v as f64).powi(2))
                .collect(),
            Sweep::K => seed::K_VALUES.iter().map(|&v| v as f64).collect(),
        };
        seed_fit(&table, &xs);
        let _ = writeln!(w);
    }

    if let Some((s, mem)) = &r.memory {
        let formula = seed::memory_bytes(s.k, s.ws, 1, s.wl);
        let _ = writeln!(
            w,
            "## GPU memory (K = {}, W_s = {}, W_l = {}, one light, {}x{} image)\n",
            s.k, s.ws, s.wl, s.size.0, s.size.1
        );
        let _ = writeln!(w, "| category | allocation | MiB |");
        let _ = writeln!(w, "|---|---|---:|");
        for (c, name) in CATEGORIES {
            for a in mem.allocations.iter().filter(|a| a.category == c) {
                let _ = writeln!(w, "| {name} | {} | {:.2} |", a.label, mib(a.bytes as f64));
            }
        }
        for (c, name) in CATEGORIES {
            let _ = writeln!(
                w,
                "| **{name}** | total | **{:.2}** |",
                mib(mem.by_category(c) as f64)
            );
        }
        let maps = mib(mem.maps() as f64);
        let _ = writeln!(
            w,
            "| **maps** (light maps + radiance geometry + accumulation) | | **{maps:.2}** |"
        );
        let _ = writeln!(
            w,
            "| **everything** | | **{:.2}** |",
            mib(mem.total() as f64)
        );
        let _ = writeln!(
            w,
            "| seed's formula 4{{[(4+4) 4/3 + 1] K W_s^2 + 7 L W_l^2}} | | {:.2} |\n",
            mib(formula)
        );
    }

    let _ = writeln!(w, "## Throughput\n");
    // The median over every setting, not the best: on a shared machine single frames can run
    // with a core to spare or without one.
    let rates: Vec<f64> = r
        .measurements
        .iter()
        .filter_map(Measurement::accumulation_rate)
        .collect();
    if !rates.is_empty() {
        let s = super::stats::summarise(&rates);
        let _ = writeln!(
            w,
            "- GPU accumulation pass: {:.1} M BSSRDF samples/s, median over the {} settings [{:.1}, {:.1}] (K W_s^2 N lights / pass time; empty texels count, so this is per texel slot)",
            s.median / 1e6,
            rates.len(),
            s.min / 1e6,
            s.max / 1e6
        );
    }
    if let Some((_, sp)) = &r.speedup {
        let _ = writeln!(
            w,
            "- CPU reference renderer: {:.2} M BSSRDF evaluations/s ({} threads, the truth render of the speed-up below)",
            sp.cpu_evaluations_per_second / 1e6,
            rayon::current_num_threads()
        );
    }
    let _ = writeln!(
        w,
        "- Bare S_d evaluations (no texture reads): see the last section\n"
    );

    if let Some((s, sp)) = &r.speedup {
        let _ = writeln!(
            w,
            "## Speed-up at equal quality (bunny potato, {}x{}, N = {}, K = {}, W_s = {}, W_l = {})\n",
            s.size.0, s.size.1, s.n, s.k, s.ws, s.wl
        );
        let _ = writeln!(
            w,
            "Truth: reference at {} spp ({:.1} s). Mean FLIP against it:\n",
            sp.truth_spp, sp.truth_seconds
        );
        let _ = writeln!(w, "| real-time frames | seconds | FLIP |");
        let _ = writeln!(w, "|---:|---:|---:|");
        for (f, t, e) in &sp.realtime {
            let _ = writeln!(w, "| {f} | {t:.3} | {e:.4} |");
        }
        let _ = writeln!(w, "\n| reference spp | seconds | FLIP |");
        let _ = writeln!(w, "|---:|---:|---:|");
        for (spp, t, e) in &sp.reference {
            let _ = writeln!(w, "| {spp} | {t:.2} | {e:.4} |");
        }
        let bound = match sp.bound {
            Bound::Interpolated => "",
            Bound::AtMost => "at most ",
            Bound::AtLeast => "at least ",
            Bound::Extrapolated => "about (extrapolated) ",
        };
        let _ = writeln!(
            w,
            "\nReal-time final FLIP {:.4}; within 10 % of it after {} frames, {:.3} s. Reference reaches FLIP {:.4} in {bound}{:.2} s. **Speed-up: {bound}{:.0}x** (target >= {SPEEDUP_TARGET:.0}x).\n",
            sp.final_flip,
            sp.converged_frames,
            sp.converged_seconds,
            sp.final_flip,
            sp.reference_seconds,
            sp.ratio()
        );
    }

    let _ = writeln!(w, "## Targets\n");
    for line in targets(r) {
        let _ = writeln!(w, "- {line}");
    }
    o
}

/// One line per target of the issue: met, missed (by how much), or not measured.
pub fn targets(r: &Results) -> Vec<String> {
    let mut t = Vec::new();
    match &r.memory {
        Some((s, mem)) if s.k == 16 && s.ws == 512 && s.wl == 512 => {
            let maps = mib(mem.maps() as f64);
            let total = mib(mem.total() as f64);
            let verdict = if maps <= MEMORY_TARGET_MIB {
                format!(
                    "met ({:.0} % of the target)",
                    100.0 * maps / MEMORY_TARGET_MIB
                )
            } else {
                format!("MISSED by {:.1} MiB", maps - MEMORY_TARGET_MIB)
            };
            t.push(format!(
                "Memory at K = 16, W_s = W_l = 512, one light <= {MEMORY_TARGET_MIB:.0} MiB: maps {maps:.1} MiB, everything {total:.1} MiB: {verdict} (seed: {:.1} MiB).",
                mib(seed::memory_bytes(16, 512, 1, 512))
            ));
        }
        _ => t.push("Memory target: not measured at K = 16, W_s = W_l = 512.".into()),
    }
    for sweep in [Sweep::N, Sweep::K, Sweep::Ws] {
        let ms: Vec<&Measurement> = r.measurements.iter().filter(|m| m.sweep == sweep).collect();
        for class in classes(&ms) {
            let of: Vec<&Measurement> = ms.iter().copied().filter(|m| m.class == class).collect();
            // "Once N is large": fit the upper part of the range where there is one.
            let upper: Vec<&Measurement> = if of.len() > 3 {
                of[1..].to_vec()
            } else {
                of.clone()
            };
            let (steady, _) = fits(&upper);
            t.push(format!(
                "Frame time linear in {} ({class}, from {} = {}): {}",
                x_name(sweep),
                sweep.name(),
                sweep.value(&upper[0].setup),
                match steady {
                    Some(l) if l.r2 >= LINEAR_R2 => format!("met, R^2 = {:.3}", l.r2),
                    Some(l) => format!("MISSED, R^2 = {:.3}", l.r2),
                    None => "not measured (fewer than two values)".into(),
                }
            ));
        }
    }
    let bunny = r.measurements.iter().find(|m| {
        m.sweep == Sweep::N && m.class == "10^4" && m.setup.n == 50 && at_seed_settings(m)
    });
    match bunny {
        Some(m) => t.push(format!(
            "10^4 model at N = 50, K = 16, W_s = 512 well under the seed's 19.8 ms: first frame {:.2} ms, steady {:.2} ms on {}: {}.",
            m.first_wall_ms,
            m.steady_wall.median,
            r.adapter,
            if m.first_wall_ms < 19.8 {
                "met".to_string()
            } else {
                format!("MISSED by {:.1} ms", m.first_wall_ms - 19.8)
            }
        )),
        None => t.push(
            "10^4 model at N = 50, K = 16, W_s = 512 under 19.8 ms: not measured at those settings by this preset (run --preset seed on a GPU).".into(),
        ),
    }
    match &r.speedup {
        Some((_, sp)) => t.push(format!(
            "Speed-up at equal quality >= {SPEEDUP_TARGET:.0}x: {}{:.0}x: {}.",
            match sp.bound {
                Bound::Interpolated => "",
                Bound::AtMost => "at most ",
                Bound::AtLeast => "at least ",
                Bound::Extrapolated => "about (extrapolated) ",
            },
            sp.ratio(),
            if sp.ratio() >= SPEEDUP_TARGET {
                "met".to_string()
            } else {
                format!("MISSED by a factor {:.1}", SPEEDUP_TARGET / sp.ratio())
            }
        )),
        None => t.push("Speed-up: not measured (--skip-speedup).".into()),
    }
    t
}

const CSV_HEADER: &str = "sweep,model,mesh,triangles,n,ws,k,wl,width,height,first_wall_ms,first_light_maps_ms,first_radiance_geometry_ms,first_accumulate_ms,first_combine_ms,steady_wall_median_ms,steady_wall_min_ms,steady_wall_max_ms,steady_light_maps_ms,steady_radiance_geometry_ms,steady_accumulate_median_ms,steady_accumulate_min_ms,steady_accumulate_max_ms,steady_combine_median_ms,steady_combine_min_ms,steady_combine_max_ms,frames,maps_mib,total_mib,seed_ms,uncovered_fraction";

fn csv_num(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{v:.4}"))
}

/// One CSV row per measurement (empty cells where a pass did not run or was not timed).
pub fn csv(r: &Results) -> String {
    let mut o = String::from(CSV_HEADER);
    o.push('\n');
    for m in &r.measurements {
        let s = &m.setup;
        let sp = &m.steady_passes;
        let cells: Vec<String> = vec![
            m.sweep.name().into(),
            m.class.into(),
            m.mesh.into(),
            m.triangles.to_string(),
            s.n.to_string(),
            s.ws.to_string(),
            s.k.to_string(),
            s.wl.to_string(),
            s.size.0.to_string(),
            s.size.1.to_string(),
            csv_num(Some(m.first_wall_ms)),
            csv_num(m.first_passes[Pass::LightMaps]),
            csv_num(m.first_passes[Pass::RadianceGeometry]),
            csv_num(m.first_passes[Pass::Accumulate]),
            csv_num(m.first_passes[Pass::Combine]),
            csv_num(Some(m.steady_wall.median)),
            csv_num(Some(m.steady_wall.min)),
            csv_num(Some(m.steady_wall.max)),
            csv_num(sp[Pass::LightMaps].map(|s| s.median)),
            csv_num(sp[Pass::RadianceGeometry].map(|s| s.median)),
            csv_num(sp[Pass::Accumulate].map(|s| s.median)),
            csv_num(sp[Pass::Accumulate].map(|s| s.min)),
            csv_num(sp[Pass::Accumulate].map(|s| s.max)),
            csv_num(sp[Pass::Combine].map(|s| s.median)),
            csv_num(sp[Pass::Combine].map(|s| s.min)),
            csv_num(sp[Pass::Combine].map(|s| s.max)),
            m.frames.to_string(),
            csv_num(Some(mib(m.memory.maps() as f64))),
            csv_num(Some(mib(m.memory.total() as f64))),
            csv_num(seed_ms(m)),
            csv_num(m.coverage.map(|c| c.uncovered_fraction())),
        ];
        o.push_str(&cells.join(","));
        o.push('\n');
    }
    o
}

/// A JSON string literal.
pub fn json_str(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\u{:04x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// A JSON number, `null` for a missing or non-finite value.
pub fn json_num(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v}"),
        _ => "null".into(),
    }
}

fn json_summary(s: Option<Summary>) -> String {
    match s {
        None => "null".into(),
        Some(s) => format!(
            "{{\"median\":{},\"min\":{},\"max\":{}}}",
            json_num(Some(s.median)),
            json_num(Some(s.min)),
            json_num(Some(s.max))
        ),
    }
}

fn json_memory(m: &MemoryReport) -> String {
    let items: Vec<String> = m
        .allocations
        .iter()
        .map(|a| {
            format!(
                "{{\"category\":{},\"label\":{},\"bytes\":{}}}",
                json_str(&format!("{:?}", a.category)),
                json_str(&a.label),
                a.bytes
            )
        })
        .collect();
    format!(
        "{{\"maps_bytes\":{},\"total_bytes\":{},\"allocations\":[{}]}}",
        m.maps(),
        m.total(),
        items.join(",")
    )
}

/// The whole run as one JSON object.
pub fn json(r: &Results) -> String {
    let ms: Vec<String> = r
        .measurements
        .iter()
        .map(|m| {
            let s = &m.setup;
            let first: Vec<String> = m.first_passes.values().map(|v| json_num(*v)).collect();
            let steady: Vec<String> = m.steady_passes.values().map(|v| json_summary(*v)).collect();
            format!(
                "{{\"sweep\":{},\"model\":{},\"mesh\":{},\"triangles\":{},\"n\":{},\"ws\":{},\"k\":{},\"wl\":{},\"size\":[{},{}],\"first_wall_ms\":{},\"first_passes_ms\":[{}],\"steady_wall_ms\":{},\"steady_passes_ms\":[{}],\"frames\":{},\"seed_ms\":{},\"uncovered_fraction\":{},\"memory\":{}}}",
                json_str(m.sweep.name()),
                json_str(m.class),
                json_str(m.mesh),
                m.triangles,
                s.n,
                s.ws,
                s.k,
                s.wl,
                s.size.0,
                s.size.1,
                json_num(Some(m.first_wall_ms)),
                first.join(","),
                json_summary(Some(m.steady_wall)),
                steady.join(","),
                m.frames,
                json_num(seed_ms(m)),
                json_num(m.coverage.map(|c| c.uncovered_fraction())),
                json_memory(&m.memory),
            )
        })
        .collect();
    let memory = r.memory.as_ref().map_or("null".into(), |(s, m)| {
        format!(
            "{{\"k\":{},\"ws\":{},\"wl\":{},\"report\":{},\"seed_formula_bytes\":{}}}",
            s.k,
            s.ws,
            s.wl,
            json_memory(m),
            json_num(Some(seed::memory_bytes(s.k, s.ws, 1, s.wl)))
        )
    });
    let speedup = r.speedup.as_ref().map_or("null".into(), |(_, sp)| {
        let curve = |c: &[(u32, f64, f32)]| -> String {
            c.iter()
                .map(|(n, t, e)| format!("[{n},{},{}]", json_num(Some(*t)), json_num(Some(*e as f64))))
                .collect::<Vec<_>>()
                .join(",")
        };
        format!(
            "{{\"truth_spp\":{},\"truth_seconds\":{},\"cpu_evaluations_per_second\":{},\"realtime\":[{}],\"reference\":[{}],\"final_flip\":{},\"converged_frames\":{},\"converged_seconds\":{},\"reference_seconds\":{},\"bound\":{},\"ratio\":{}}}",
            sp.truth_spp,
            json_num(Some(sp.truth_seconds)),
            json_num(Some(sp.cpu_evaluations_per_second)),
            curve(&sp.realtime),
            curve(&sp.reference),
            json_num(Some(sp.final_flip as f64)),
            sp.converged_frames,
            json_num(Some(sp.converged_seconds)),
            json_num(Some(sp.reference_seconds)),
            json_str(&format!("{:?}", sp.bound)),
            json_num(Some(sp.ratio())),
        )
    });
    let targets: Vec<String> = targets(r).iter().map(|t| json_str(t)).collect();
    format!(
        "{{\"preset\":{},\"adapter\":{},\"timestamps\":{},\"release\":{},\"passes\":[{}],\"seconds\":{},\"measurements\":[{}],\"memory\":{memory},\"speedup\":{speedup},\"targets\":[{}]}}\n",
        json_str(&r.preset),
        json_str(&r.adapter),
        r.timestamps,
        r.release,
        Pass::iter()
            .map(|p| json_str(p.name()))
            .collect::<Vec<_>>()
            .join(","),
        json_num(Some(r.seconds)),
        ms.join(","),
        targets.join(",")
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use lucent_engine::gpu::timing::PerPass;

    #[test]
    fn json_strings_are_escaped() {
        assert_eq!(json_str("a\"b\\c\nd\u{1}"), "\"a\\\"b\\\\c\\nd\\u0001\"");
        assert_eq!(json_num(Some(f64::NAN)), "null");
        assert_eq!(json_num(None), "null");
        assert_eq!(json_num(Some(1.5)), "1.5");
    }

    fn measurement(sweep: Sweep, class: &'static str, n: u32, ms: f64) -> Measurement {
        let s = Summary {
            median: ms,
            min: ms,
            max: ms,
        };
        Measurement {
            sweep,
            class,
            mesh: "m.obj",
            triangles: 10,
            setup: Setup {
                n,
                ws: 512,
                k: 16,
                wl: 512,
                size: (64, 64),
            },
            first_wall_ms: 2.0 * ms,
            first_passes: PerPass::from_fn(|p| {
                Some(match p {
                    Pass::Accumulate => ms,
                    Pass::Combine => 0.5,
                    _ => 1.0,
                })
            }),
            steady_wall: s,
            steady_passes: PerPass::from_fn(|p| {
                matches!(p, Pass::Accumulate | Pass::Combine).then_some(s)
            }),
            frames: 3,
            memory: MemoryReport::default(),
            coverage: None,
        }
    }

    #[test]
    fn seed_figures_are_found_for_the_measured_value() {
        let m = measurement(Sweep::N, "10^5", 50, 1.0);
        assert_eq!(seed_ms(&m), Some(140.6));
        assert!(at_seed_settings(&m));
        let mut k = measurement(Sweep::K, "10^6", 50, 1.0);
        k.setup.k = 32;
        assert_eq!(seed_ms(&k), Some(363.5));
        k.setup.k = 5;
        assert_eq!(seed_ms(&k), None);
    }

    #[test]
    fn csv_rows_have_as_many_cells_as_the_header() {
        let r = Results {
            preset: "t".into(),
            adapter: "a".into(),
            timestamps: true,
            release: false,
            warmup: 1,
            measurements: vec![
                measurement(Sweep::N, "10^4", 1, 1.0),
                measurement(Sweep::N, "10^4", 10, 2.0),
            ],
            memory: None,
            speedup: None,
            seconds: 1.0,
        };
        let text = csv(&r);
        let columns = CSV_HEADER.split(',').count();
        assert!(
            text.lines().all(|l| l.split(',').count() == columns),
            "{text}"
        );
        assert_eq!(text.lines().count(), 3);
        // A perfectly linear N sweep is reported as linear.
        assert!(
            targets(&r)
                .iter()
                .any(|t| t.contains("linear in N") && t.contains("met"))
        );
        assert!(markdown(&r).contains("| 10^4 | 10 | 10 | 4.00 |"));
    }
}
