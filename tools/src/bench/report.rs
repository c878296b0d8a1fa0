//! `lucent bench`'s reports: the Markdown printed to stdout (the thesis's figures beside ours,
//! scaling fits, memory, throughput, speed-up and the targets), and the CSV and JSON files
//! ([`files`]).

use super::measure::{Measurement, Setup, Sweep};
use super::speedup::{Bound, Speedup};
use super::stats::{Line, Summary, fit_line};
use super::thesis;
use lucent_engine::gpu::memory::{Category, MemoryReport};
use lucent_engine::gpu::timing::Pass;
use std::fmt::Write;

mod files;
pub use files::{csv, json};

/// The memory target at K = 16, W_s = W_l = 512, one light (the issue's), in MiB.
pub const MEMORY_TARGET_MIB: f64 = 64.0;
/// The speed-up target at equal quality.
pub const SPEEDUP_TARGET: f64 = 1000.0;
/// The reference renderer's S_d rate as a fraction of the bare directional rate that counts as
/// met: a fifth.
pub const EVALUATION_RATIO_TARGET: f64 = 0.2;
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

/// The thesis's figure for a measurement, where the thesis measured that model and value.
pub fn thesis_ms(m: &Measurement) -> Option<f64> {
    let v = m.sweep.value(&m.setup);
    match m.sweep {
        Sweep::N => thesis::lookup(thesis::BY_N, &thesis::N_VALUES, m.class, v),
        Sweep::Ws => thesis::lookup(thesis::BY_WS, &thesis::WS_VALUES, m.class, v),
        Sweep::K => thesis::lookup(thesis::BY_K, &thesis::K_VALUES, m.class, v),
    }
}

/// Whether a measurement used the thesis's own settings for its table (only the varied parameter
/// differs from N = 50, K = 16, W_s = 512), so that its figure is directly comparable.
pub fn at_thesis_settings(m: &Measurement) -> bool {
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
        "Times in ms. *first* = first frame (every map rendered: light maps, radiance geometry, accumulation, combination), wall clock to device idle. *steady* = later frames (accumulation + combination only; the maps are re-rendered only on change), median [min, max] of the measured frames. Pass times are GPU timestamps. *thesis* = the thesis's GTX 780 Ti figure (it re-rendered every map every frame, so it compares with *first*).\n"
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
            "| model | triangles | {} | first | light maps | radiance geom. | accumulate | combine | steady | steady accumulate | steady combine | thesis | uncovered |",
            sweep.name()
        );
        let _ = writeln!(
            w,
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        );
        for m in &ms {
            let thesis = thesis_ms(m).map_or("-".into(), |v| {
                if at_thesis_settings(m) {
                    format!("{v:.1}")
                } else {
                    format!("({v:.1})")
                }
            });
            let _ = writeln!(
                w,
                "| {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {thesis} | {} |",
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
        if ms.iter().any(|m| !at_thesis_settings(m)) {
            let _ = writeln!(
                w,
                "Thesis figures in parentheses were measured at the thesis's settings (N = 50, K = 16, W_s = 512), not these.\n"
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
        let mut thesis_fit = |table: &[(&str, Vec<f64>)], xs: &[f64]| {
            for (class, row) in table {
                let pts: Vec<(f64, f64)> = xs.iter().copied().zip(row.iter().copied()).collect();
                let _ = writeln!(
                    w,
                    "- thesis {class}: {}",
                    line_text(fit_line(&pts), x_name(sweep))
                );
            }
        };
        let table: Vec<(&str, Vec<f64>)> = match sweep {
            Sweep::N => thesis::BY_N.iter().map(|(c, v)| (*c, v.to_vec())).collect(),
            Sweep::Ws => thesis::BY_WS
                .iter()
                .map(|(c, v)| (*c, v.to_vec()))
                .collect(),
            Sweep::K => thesis::BY_K.iter().map(|(c, v)| (*c, v.to_vec())).collect(),
        };
        let xs: Vec<f64> = match sweep {
            Sweep::N => thesis::N_VALUES.iter().map(|&v| v as f64).collect(),
            Sweep::Ws => thesis::WS_VALUES
                .iter()
                .map(|&v| (v as f64).powi(2))
                .collect(),
            Sweep::K => thesis::K_VALUES.iter().map(|&v| v as f64).collect(),
        };
        thesis_fit(&table, &xs);
        let _ = writeln!(w);
    }

    if let Some((s, mem)) = &r.memory {
        let formula = thesis::memory_bytes(s.k, s.ws, 1, s.wl);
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
            "| thesis's formula 4{{[(4+4) 4/3 + 1] K W_s^2 + 7 L W_l^2}} | | {:.2} |\n",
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
            "- CPU reference renderer: {:.2} M S_d evaluations/s (the truth render of the speed-up below); bare directional S_d on its material: {:.2} M/s; reference / bare: {:.1} % ({} threads, both in this run; an S_d evaluation is one (x_i, x_o) pair for the three channels)",
            sp.cpu_evaluations_per_second / 1e6,
            sp.bare_evaluations_per_second / 1e6,
            100.0 * sp.evaluation_ratio(),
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
        let bound = bound_words(sp.bound);
        let _ = writeln!(
            w,
            "\nReal-time final FLIP {:.4}; within 10 % of it after {} frames, {:.3} s. Reference reaches FLIP {:.4} in {bound}{:.2} s. **Speed-up: {}** (target >= {SPEEDUP_TARGET:.0}x).\n",
            sp.final_flip,
            sp.converged_frames,
            sp.converged_seconds,
            sp.final_flip,
            sp.reference_seconds,
            speedup_words(sp)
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
                "Memory at K = 16, W_s = W_l = 512, one light <= {MEMORY_TARGET_MIB:.0} MiB: maps {maps:.1} MiB, everything {total:.1} MiB: {verdict} (thesis: {:.1} MiB).",
                mib(thesis::memory_bytes(16, 512, 1, 512))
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
        m.sweep == Sweep::N && m.class == "10^4" && m.setup.n == 50 && at_thesis_settings(m)
    });
    match bunny {
        Some(m) => t.push(format!(
            "10^4 model at N = 50, K = 16, W_s = 512 well under the thesis's 19.8 ms: first frame {:.2} ms, steady {:.2} ms on {}: {}.",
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
            "10^4 model at N = 50, K = 16, W_s = 512 under 19.8 ms: not measured at those settings by this preset (run --preset thesis on a GPU).".into(),
        ),
    }
    match &r.speedup {
        Some((_, sp)) => t.push(format!(
            "Speed-up at equal quality >= {SPEEDUP_TARGET:.0}x: {}: {}.",
            speedup_words(sp),
            if sp.ratio() >= SPEEDUP_TARGET {
                "met".to_string()
            } else {
                format!("MISSED by a factor {:.1}", SPEEDUP_TARGET / sp.ratio())
            }
        )),
        None => t.push("Speed-up: not measured (--skip-speedup).".into()),
    }
    if let Some((_, sp)) = &r.speedup {
        let ratio = sp.evaluation_ratio();
        t.push(format!(
            "Reference renderer's S_d rate >= {:.0} % of the bare directional rate: {:.1} %: {}.",
            100.0 * EVALUATION_RATIO_TARGET,
            100.0 * ratio,
            if ratio >= EVALUATION_RATIO_TARGET {
                "met".to_string()
            } else {
                format!("MISSED by a factor {:.1}", EVALUATION_RATIO_TARGET / ratio)
            }
        ));
    }
    t
}

/// How the speed-up's reference time was found, as words before the figure.
fn bound_words(bound: Bound) -> &'static str {
    match bound {
        Bound::Interpolated => "",
        Bound::AtMost => "at most ",
        Bound::AtLeast => "at least ",
        Bound::Extrapolated => "about (extrapolated) ",
    }
}

/// The speed-up with its bound, to two significant digits below 10 (a real-time renderer
/// slower than the reference reads `0.11x`, not `0x`).
fn speedup_words(sp: &Speedup) -> String {
    let ratio = sp.ratio();
    let digits = if ratio >= 10.0 {
        0
    } else if ratio >= 1.0 {
        1
    } else {
        2
    };
    format!("{}{ratio:.digits$}x", bound_words(sp.bound))
}

#[cfg(test)]
mod tests {
    use super::*;
    use lucent_engine::gpu::timing::PerPass;

    pub(super) fn measurement(sweep: Sweep, class: &'static str, n: u32, ms: f64) -> Measurement {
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
    fn speedups_below_ten_keep_their_digits() {
        let speedup = |reference_seconds: f64, bound: Bound| Speedup {
            truth_spp: 2048,
            truth_seconds: 1.0,
            cpu_evaluations_per_second: 1.0,
            bare_evaluations_per_second: 1.0,
            realtime: Vec::new(),
            final_flip: 0.006,
            converged_frames: 8,
            converged_seconds: 62.843,
            reference: Vec::new(),
            reference_seconds,
            bound,
        };
        assert_eq!(speedup_words(&speedup(6.68, Bound::Interpolated)), "0.11x");
        assert_eq!(
            speedup_words(&speedup(314.2, Bound::AtMost)),
            "at most 5.0x"
        );
        assert_eq!(
            speedup_words(&speedup(62_843.0, Bound::AtLeast)),
            "at least 1000x"
        );
    }

    #[test]
    fn thesis_figures_are_found_for_the_measured_value() {
        let m = measurement(Sweep::N, "10^5", 50, 1.0);
        assert_eq!(thesis_ms(&m), Some(140.6));
        assert!(at_thesis_settings(&m));
        let mut k = measurement(Sweep::K, "10^6", 50, 1.0);
        k.setup.k = 32;
        assert_eq!(thesis_ms(&k), Some(363.5));
        k.setup.k = 5;
        assert_eq!(thesis_ms(&k), None);
    }

    pub(super) fn results(measurements: Vec<Measurement>) -> Results {
        Results {
            preset: "t \"q\"\n".into(),
            adapter: "a".into(),
            timestamps: true,
            release: false,
            warmup: 1,
            measurements,
            memory: None,
            speedup: None,
            seconds: 1.0,
        }
    }
}
