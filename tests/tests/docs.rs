//! The documentation is checked against the code, so that it cannot drift silently:
//!
//! - every ```` ```ron ```` block of `docs/SCENE.md` parses and validates with `lucent_formats`
//!   (whole scenes as written, light lists through the loader, fragments completed into a small
//!   scene), and the examples show every material form, light kind, direction form, tone map and
//!   model;
//! - `docs/SCENE.md` names every field and variant of the scene format in its text or tables
//!   (not only in an example), with the list taken from
//!   the source of `formats/src/{scene,material,envlights}.rs`, so a new field fails here until it
//!   is documented;
//! - the settings ranges `docs/SCENE.md` gives are the ones the validator enforces;
//! - `docs/MATERIALS.md` holds every preset with the coefficients the code holds;
//! - every Markdown document that a `.rs`, `.wgsl` or `.md` file of the repository names exists,
//!   and every section a citation "(name) section N" gives is a heading `## N.` of that document;
//! - nothing refers to files outside the repository.

use lucent_formats::envlights;
use lucent_formats::material::PRESETS;
use lucent_formats::scene::{self, Scene};
use lucent_tests::workspace_root;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A fenced code block: the line of its opening fence (1-based), its info string and its text.
struct Block {
    line: usize,
    info: String,
    text: String,
}

/// Every fenced code block of a Markdown text.
fn fenced_blocks(md: &str) -> Vec<Block> {
    let mut blocks = Vec::new();
    let mut open: Option<Block> = None;
    for (i, line) in md.lines().enumerate() {
        let trimmed = line.trim_start();
        if let Some(rest) = trimmed.strip_prefix("```") {
            match open.take() {
                Some(b) => blocks.push(b),
                None => {
                    open = Some(Block {
                        line: i + 1,
                        info: rest.trim().to_string(),
                        text: String::new(),
                    })
                }
            }
        } else if let Some(b) = open.as_mut() {
            b.text.push_str(line);
            b.text.push('\n');
        }
    }
    assert!(open.is_none(), "an unclosed code fence");
    blocks
}

fn ron_blocks(md: &str) -> Vec<Block> {
    fenced_blocks(md)
        .into_iter()
        .filter(|b| b.info.split_whitespace().next() == Some("ron"))
        .collect()
}

/// The text without `//` line comments (RON strings in the examples hold no `//`).
fn without_comments(text: &str) -> String {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The keys of the `key: value` entries at the top level of a fragment (outside any brackets
/// and strings), in order.
fn top_level_keys(fragment: &str) -> Vec<String> {
    let mut keys = Vec::new();
    let mut depth = 0i32;
    let mut in_string = false;
    // The identifier just before the current character, and whether whitespace followed it.
    let mut ident = String::new();
    let mut ended = false;
    for c in fragment.chars() {
        if in_string {
            in_string = c != '"';
            continue;
        }
        if c.is_alphanumeric() || c == '_' {
            if ended {
                ident.clear();
                ended = false;
            }
            ident.push(c);
            continue;
        }
        if c.is_whitespace() {
            ended = !ident.is_empty();
            continue;
        }
        match c {
            ':' if depth == 0 && !ident.is_empty() => keys.push(ident.clone()),
            '"' => in_string = true,
            '(' | '[' | '{' => depth += 1,
            ')' | ']' | '}' => depth -= 1,
            _ => {}
        }
        ident.clear();
        ended = false;
    }
    keys
}

/// Fields of `Scene` and of `Object`, and the values a fragment's scene takes for the ones it
/// leaves out: paths are relative to `content/scenes/`, where the examples are validated.
const SCENE_BASE: &[(&str, &str)] = &[
    ("unit_mm", "10.0"),
    ("camera", "(eye: (0.0, 5.0, 28.0), target: (0.0, 4.8, 0.0))"),
    ("settings", ""),
    ("objects", ""),
    (
        "lights",
        "[Directional(direction: (0.0, 1.0, 0.0), irradiance: 1.0)]",
    ),
];
const OBJECT_BASE: &[(&str, &str)] = &[
    ("name", ""),
    ("mesh", "\"../meshes/bunny_3k.obj\""),
    ("transform", ""),
    ("material", "Preset(name: \"potato\")"),
    ("directions", ""),
];

/// Completes a fragment of scene or object fields into a whole scene's text.
fn complete(fragment: &str) -> Result<String, String> {
    let keys = top_level_keys(fragment);
    if keys.is_empty() {
        return Err("no `field: value` entries found".into());
    }
    let known = |base: &[(&str, &str)]| keys.iter().all(|k| base.iter().any(|(n, _)| n == k));
    let fill = |base: &[(&str, &str)]| {
        base.iter()
            .filter(|(n, v)| !v.is_empty() && !keys.iter().any(|k| k == n))
            .map(|(n, v)| format!("{n}: {v},\n"))
            .collect::<String>()
    };
    let body = if fragment.trim_end().ends_with(',') {
        fragment.trim_end().to_string()
    } else {
        format!("{},", fragment.trim_end())
    };
    if known(SCENE_BASE) {
        let object = format!("({})", fill(OBJECT_BASE));
        let objects = if keys.iter().any(|k| k == "objects") {
            String::new()
        } else {
            format!("objects: [{object}],\n")
        };
        Ok(format!("Scene(\n{}{objects}{body}\n)", fill(SCENE_BASE)))
    } else if known(OBJECT_BASE) {
        Ok(format!(
            "Scene(\n{}objects: [(\n{}{body}\n)],\n)",
            fill(SCENE_BASE),
            fill(OBJECT_BASE)
        ))
    } else {
        Err(format!(
            "keys {keys:?} are neither all scene fields nor all object fields"
        ))
    }
}

/// A name (the first identifier of its `Debug` form) for the variant of an enum value.
fn variant<T: std::fmt::Debug>(v: &T) -> String {
    format!("{v:?}")
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .next()
        .unwrap_or("")
        .to_string()
}

/// What the examples of `docs/SCENE.md` showed: per enum, the variants some example uses.
#[derive(Default)]
struct Shown {
    variants: BTreeMap<&'static str, BTreeSet<String>>,
    /// Every field name that appears when the parsed example scenes are written back as RON.
    serialised_fields: BTreeSet<String>,
}

impl Shown {
    fn add(&mut self, s: &Scene) {
        let mut note = |e: &'static str, v: String| {
            self.variants.entry(e).or_default().insert(v);
        };
        note("ToneMap", variant(&s.settings.tone_map));
        note("BssrdfModel", variant(&s.settings.model));
        for o in &s.objects {
            note("Material", variant(&o.material));
            note("Directions", variant(&o.directions));
        }
        for l in &s.lights {
            note("Light", variant(l));
        }
        self.serialised_fields
            .extend(top_level_keys_anywhere(&scene::to_ron(s)));
    }
}

/// Every identifier directly followed by `:` anywhere in a RON text (its field names).
fn top_level_keys_anywhere(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let chars: Vec<char> = text.chars().collect();
    let mut in_string = false;
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if in_string {
            in_string = c != '"';
            i += 1;
            continue;
        }
        if c == '"' {
            in_string = true;
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            if chars.get(i) == Some(&':') {
                out.insert(chars[start..i].iter().collect());
            }
            continue;
        }
        i += 1;
    }
    out
}

fn scene_md() -> (PathBuf, String) {
    let path = workspace_root().join("docs/SCENE.md");
    let text = read(&path);
    (path, text)
}

/// Parses and validates every RON example of `docs/SCENE.md`; returns what they showed.
fn check_scene_examples() -> Shown {
    let (_, md) = scene_md();
    let blocks = ron_blocks(&md);
    assert!(
        blocks.len() >= 10,
        "docs/SCENE.md has only {} ron blocks",
        blocks.len()
    );
    let scenes_dir = workspace_root().join("content/scenes");
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let mut shown = Shown::default();
    let mut failures = Vec::new();
    for b in &blocks {
        let code = without_comments(&b.text);
        let start = code.trim_start();
        // Where the example is taken to lie: relative paths resolve against content/scenes/.
        let path = scenes_dir.join(format!("SCENE.md-line-{}.ron", b.line));
        let result = if start.starts_with("EnvironmentLights(") {
            let file = tmp.join(format!("SCENE.md-line-{}.ron", b.line));
            std::fs::write(&file, &b.text).expect("temporary light list");
            envlights::load(&file)
                .map(|_| ())
                .map_err(|e| e.to_string())
        } else {
            let text = if start.starts_with("Scene(") {
                Ok(b.text.clone())
            } else {
                complete(&code)
            };
            text.and_then(|t| {
                let s = scene::parse(&t, &path).map_err(|e| format!("{e}\n{t}"))?;
                shown.add(&s);
                scene::validate(&path, s)
                    .map(|_| ())
                    .map_err(|e| format!("{e}\n{t}"))
            })
        };
        if let Err(e) = result {
            failures.push(format!("docs/SCENE.md line {}: {e}", b.line));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} ron blocks of docs/SCENE.md fail:\n\n{}",
        failures.len(),
        blocks.len(),
        failures.join("\n\n")
    );
    shown
}

#[test]
fn every_scene_md_example_parses_and_validates() {
    check_scene_examples();
}

/// What the scene format's source declares: per serde type, its fields, and per enum its
/// variants (with the fields of struct variants).
#[derive(Debug, Default)]
struct Declared {
    /// (type, member) for every struct field and struct-variant field.
    fields: BTreeSet<(String, String)>,
    /// (enum, variant).
    variants: BTreeSet<(String, String)>,
}

fn leading_ident(s: &str) -> Option<String> {
    let id: String = s
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    (!id.is_empty() && !id.starts_with(|c: char| c.is_ascii_digit())).then_some(id)
}

/// Reads the structs and enums that derive `Deserialize` from a Rust source file: a plain line
/// reader for the formats crate's style (one field or variant per line, rustfmt layout).
fn declared_in(source: &str, out: &mut Declared) {
    let mut deserialize = false;
    // (type name, is enum, brace depth inside the item, current struct variant)
    let mut item: Option<(String, bool, i32, Option<String>)> = None;
    for raw in source.lines() {
        let line = raw.split("//").next().unwrap_or("").trim();
        if let Some((name, is_enum, depth, current)) = item.as_mut() {
            if *depth == 1 && !line.starts_with("#[") {
                if *is_enum {
                    if let Some(v) = leading_ident(line) {
                        out.variants.insert((name.clone(), v.clone()));
                        // A struct variant: its fields follow on the next lines, or on this one
                        // (`Opaque { albedo: Rgb },`).
                        if let Some((_, inline)) = line.split_once('{') {
                            let inline = inline.split('}').next().unwrap_or("");
                            for part in inline.split(',') {
                                let part = part.trim();
                                if let Some(f) = leading_ident(part)
                                    && part[f.len()..].starts_with(':')
                                {
                                    out.fields.insert((format!("{name}::{v}"), f));
                                }
                            }
                            if !line.contains('}') {
                                *current = Some(v);
                            }
                        }
                    }
                } else {
                    let line = line.trim_start_matches("pub ");
                    if let Some(f) = leading_ident(line)
                        && line[f.len()..].starts_with(':')
                    {
                        out.fields.insert((name.clone(), f));
                    }
                }
            } else if *depth == 2
                && let Some(v) = current.as_ref()
                && let Some(f) = leading_ident(line)
                && line[f.len()..].starts_with(':')
            {
                out.fields.insert((format!("{name}::{v}"), f));
            }
            *depth += line.matches('{').count() as i32 - line.matches('}').count() as i32;
            if *depth == 1 && line.starts_with('}') {
                *current = None;
            }
            if *depth <= 0 {
                item = None;
            }
            continue;
        }
        if line.starts_with("#[derive(") && line.contains("Deserialize") {
            deserialize = true;
            continue;
        }
        for (prefix, is_enum) in [("pub struct ", false), ("pub enum ", true)] {
            if let Some(rest) = line.strip_prefix(prefix) {
                if deserialize && line.ends_with('{') {
                    let name = leading_ident(rest).expect("a type name");
                    item = Some((name, is_enum, 1, None));
                }
                deserialize = false;
            }
        }
        if line.starts_with("fn ") || line.starts_with("pub fn ") || line.starts_with("impl") {
            deserialize = false;
        }
    }
}

fn declared() -> Declared {
    let mut d = Declared::default();
    for f in ["scene.rs", "material.rs", "envlights.rs"] {
        declared_in(&read(&workspace_root().join("formats/src").join(f)), &mut d);
    }
    // The reader must have found the format's core, or it is broken rather than the docs.
    for (t, f) in [
        ("Scene", "unit_mm"),
        ("Settings", "samples"),
        ("Light::Point", "intensity"),
    ] {
        assert!(
            d.fields.contains(&(t.to_string(), f.to_string())),
            "the source reader did not find {t}.{f}: {d:?}"
        );
    }
    d
}

/// Every identifier inside the code spans of a Markdown text's prose and tables (not its code
/// blocks: an example alone does not document a field).
fn code_identifiers(md: &str) -> BTreeSet<String> {
    let mut code = String::new();
    let mut in_block = false;
    for line in md.lines() {
        if line.trim_start().starts_with("```") {
            in_block = !in_block;
            continue;
        }
        if in_block {
            continue;
        }
        for (i, span) in line.split('`').enumerate() {
            if i % 2 == 1 {
                code.push(' ');
                code.push_str(span);
            }
        }
    }
    code.split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty())
        .map(str::to_string)
        .collect()
}

#[test]
fn scene_md_names_every_field_and_variant() {
    let d = declared();
    let (_, md) = scene_md();
    let documented = code_identifiers(&md);
    let missing: Vec<String> = d
        .fields
        .iter()
        .filter(|(_, f)| !documented.contains(f))
        .map(|(t, f)| format!("field {t}.{f}"))
        .chain(
            d.variants
                .iter()
                .filter(|(_, v)| !documented.contains(v))
                .map(|(e, v)| format!("variant {e}::{v}")),
        )
        .collect();
    assert!(
        missing.is_empty(),
        "docs/SCENE.md does not name (as `code` outside the examples) these parts of the scene \
         format declared in formats/src: {}",
        missing.join(", ")
    );
}

#[test]
fn scene_md_examples_show_every_form_and_the_source_reader_sees_every_field() {
    let shown = check_scene_examples();
    let d = declared();
    // Every variant of the enums a scene chooses between has an example.
    let mut missing = Vec::new();
    for e in ["Material", "Light", "Directions", "ToneMap", "BssrdfModel"] {
        let variants: Vec<&String> = d
            .variants
            .iter()
            .filter(|(en, _)| en == e)
            .map(|(_, v)| v)
            .collect();
        assert!(
            !variants.is_empty(),
            "no variants of {e} found in formats/src"
        );
        let seen = shown.variants.get(e).cloned().unwrap_or_default();
        missing.extend(
            variants
                .into_iter()
                .filter(|v| !seen.contains(*v))
                .map(|v| format!("{e}::{v}")),
        );
    }
    assert!(
        missing.is_empty(),
        "no ron example of docs/SCENE.md uses {}",
        missing.join(", ")
    );
    // The source reader is checked against serde: every field name serde writes for the example
    // scenes is one the reader found.
    let names: BTreeSet<&String> = d.fields.iter().map(|(_, f)| f).collect();
    let unseen: Vec<&String> = shown
        .serialised_fields
        .iter()
        .filter(|f| !names.contains(f))
        .collect();
    assert!(
        unseen.is_empty(),
        "the source reader of this test missed fields that serde writes: {unseen:?}"
    );
    assert!(shown.serialised_fields.len() >= 30);
}

/// The header and the rows (cells without their backticks) of the first table under the
/// heading `## N.` of a Markdown text.
fn table_in_section(md: &str, section: u32) -> (Vec<String>, Vec<Vec<String>>) {
    let heading = format!("## {section}.");
    let cells = |l: &str| -> Vec<String> {
        l.trim()
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().trim_matches('`').to_string())
            .collect()
    };
    let mut lines = md
        .lines()
        .skip_while(|l| !l.starts_with(&heading))
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'));
    let header = lines.next().map(cells).unwrap_or_default();
    let rows = lines.skip(1).map(cells).collect();
    (header, rows)
}

/// Whether a scene whose settings hold `field: value` passes parsing and validation.
fn settings_valid(field: &str, value: &str) -> bool {
    let text = complete(&format!("settings: ({field}: {value}),")).expect("a settings fragment");
    let path = workspace_root().join("content/scenes/settings-range.ron");
    scene::parse(&text, &path)
        .ok()
        .is_some_and(|s| scene::validate(&path, s).is_ok())
}

/// The ranges `docs/SCENE.md` gives for the settings are the ones the validator enforces: each
/// bound is accepted and the value just beyond it rejected.
#[test]
fn scene_md_settings_ranges_are_the_validators() {
    let (_, md) = scene_md();
    let (header, rows) = table_in_section(&md, 4);
    let column = header
        .iter()
        .position(|h| h == "valid values")
        .expect("the settings table has a \"valid values\" column");
    let mut checked = 0;
    let mut wrong = Vec::new();
    for row in &rows {
        let field = row[0].as_str();
        let valid = row[column].as_str();
        // `size` takes one value for both dimensions.
        let value = |v: String| {
            if field == "size" {
                format!("({v}, {v})")
            } else {
                v
            }
        };
        let words: Vec<&str> = valid
            .split_whitespace()
            .map(|w| w.trim_end_matches(','))
            .collect();
        let int = |i: usize| words.get(i).and_then(|w| w.parse::<u64>().ok());
        let cases: Vec<(String, bool)> = match (words.as_slice(), int(0), int(2)) {
            ([_, "to", ..], Some(lo), Some(hi)) => {
                let mut c = vec![(lo.to_string(), true), (hi.to_string(), true)];
                c.push(((hi + 1).to_string(), false));
                if lo > 0 {
                    c.push(((lo - 1).to_string(), false));
                }
                c
            }
            (["at", "least", n], ..) => {
                let n: u64 = n.parse().expect("a number after \"at least\"");
                vec![(n.to_string(), true), ((n - 1).to_string(), false)]
            }
            (["finite", ">", "0"], ..) => vec![("0.001".into(), true), ("0.0".into(), false)],
            (["finite", ">=", "0"], ..) => vec![("0.0".into(), true), ("-0.001".into(), false)],
            _ => continue,
        };
        for (v, accepted) in cases {
            checked += 1;
            let v = value(v);
            if settings_valid(field, &v) != accepted {
                let verdict = if accepted { "rejects" } else { "accepts" };
                wrong.push(format!(
                    "{field}: docs/SCENE.md says \"{valid}\", but the validator {verdict} {v}"
                ));
            }
        }
    }
    assert!(
        checked >= 20,
        "only {checked} range cases found in the settings table"
    );
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The numbers of a table cell (`0.68, 0.70, 0.55`; `inf` for an unbounded range).
fn numbers(cell: &str) -> Vec<f64> {
    cell.split(',')
        .map(|s| {
            let s = s.trim();
            if s == "inf" {
                f64::INFINITY
            } else {
                s.parse()
                    .unwrap_or_else(|_| panic!("\"{s}\" is not a number"))
            }
        })
        .collect()
}

/// `a` equals `b` to the `digits` significant digits `a` was rounded to.
fn same_rounded(a: f64, b: f64, digits: i32) -> bool {
    if a.is_infinite() || b.is_infinite() || a == 0.0 || b == 0.0 {
        return a == b || (a.abs() < 1e-12 && b.abs() < 1e-12);
    }
    (a - b).abs() <= 0.5 * 10f64.powi(b.abs().log10().floor() as i32 - digits + 1) * 1.0001
}

#[test]
fn materials_md_holds_every_preset_with_the_codes_coefficients() {
    let path = workspace_root().join("docs/MATERIALS.md");
    let md = read(&path);
    let mut header: Vec<String> = Vec::new();
    let mut found = BTreeSet::new();
    let mut errors = Vec::new();
    for line in md.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<String> = line
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().trim_matches('`').to_string())
            .collect();
        if cells[0] == "name" {
            header = cells;
            continue;
        }
        let Some(p) = PRESETS.iter().find(|p| p.name == cells[0]) else {
            continue;
        };
        found.insert(p.name);
        let m = p.medium;
        let sp = m.sigma_s_prime();
        let tr = m.sigma_tr();
        for (h, cell) in header.iter().zip(&cells).skip(1) {
            // Coefficients are written as the code holds them; derived values to 3 digits.
            let (want, digits): (Vec<f64>, i32) = match h.as_str() {
                "sigma_a" => (m.sigma_a.map(f64::from).to_vec(), 6),
                "sigma_s" => (m.sigma_s.map(f64::from).to_vec(), 6),
                "sigma_s'" => (sp.map(f64::from).to_vec(), 6),
                "g" => (m.g.map(f64::from).to_vec(), 6),
                "eta" => (vec![f64::from(m.eta)], 6),
                "sigma_tr" => (tr.map(f64::from).to_vec(), 3),
                "range (mm)" => (tr.map(|t| 1.0 / f64::from(t)).to_vec(), 3),
                other => panic!("docs/MATERIALS.md: unknown column \"{other}\""),
            };
            let got = numbers(cell);
            let ok = got.len() == want.len()
                && got
                    .iter()
                    .zip(&want)
                    .all(|(g, w)| same_rounded(*g, *w, digits));
            if !ok {
                errors.push(format!("{} {h}: doc {got:?}, code {want:?}", p.name));
            }
        }
    }
    let absent: Vec<&str> = PRESETS
        .iter()
        .map(|p| p.name)
        .filter(|n| !found.contains(n))
        .collect();
    assert!(
        absent.is_empty(),
        "docs/MATERIALS.md lacks presets {absent:?}"
    );
    assert!(
        errors.is_empty(),
        "docs/MATERIALS.md differs from formats/src/material.rs:\n{}",
        errors.join("\n")
    );
}

/// Every file of the repository with one of `exts`, outside build output and hidden folders.
fn repo_files(exts: &[&str]) -> Vec<PathBuf> {
    fn walk(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.expect("readable directory entry").path())
            .collect();
        entries.sort();
        for p in entries {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if p.is_dir() {
                if !(name.starts_with('.') || name == "target" || name == "out") {
                    walk(&p, exts, out);
                }
            } else if exts.iter().any(|e| name.ends_with(&format!(".{e}"))) {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(&workspace_root(), exts, &mut out);
    out
}

/// The lines of a file that can refer to documents: comments and code of `.rs` and `.wgsl`
/// files with their comment markers removed, and the prose of `.md` files (fenced blocks hold
/// commands and their output files, not references).
fn prose_lines(path: &Path) -> Vec<String> {
    let text = read(path);
    let md = path.extension().is_some_and(|e| e == "md");
    let mut in_block = false;
    let mut out = Vec::new();
    for line in text.lines() {
        let t = line.trim();
        if md && t.starts_with("```") {
            in_block = !in_block;
            out.push(String::new());
            continue;
        }
        if in_block {
            out.push(String::new());
            continue;
        }
        let t = t
            .trim_start_matches("//!")
            .trim_start_matches("///")
            .trim_start_matches("//");
        out.push(t.trim().to_string());
    }
    out
}

/// The numbered sections of a Markdown file: headings `## N. Title`.
fn sections(md: &str) -> BTreeSet<u32> {
    md.lines()
        .filter_map(|l| l.strip_prefix("## "))
        .filter_map(|l| l.split_once('.'))
        .filter_map(|(n, _)| n.trim().parse().ok())
        .collect()
}

fn is_name_char(c: char) -> bool {
    c.is_alphanumeric() || matches!(c, '_' | '.' | '/' | '-')
}

/// The document names in a text (a name ending in `.md`, with any path written before it),
/// with the byte offset just after each.
fn md_names(text: &str) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    for (at, _) in text.match_indices(".md") {
        let end = at + 3;
        if text[end..].starts_with(|c: char| c.is_alphanumeric() || c == '_' || c == '-') {
            continue;
        }
        let start = text[..at]
            .char_indices()
            .rev()
            .take_while(|(_, c)| is_name_char(*c))
            .last()
            .map_or(at, |(i, _)| i);
        let name = text[start..end].trim_start_matches(['.', '/']);
        if name.len() > 3 && name.starts_with(|c: char| c.is_alphabetic()) {
            out.push((name.to_string(), end));
        }
    }
    out
}

/// The section numbers cited right after a document name: ` section 5`, `` ` sections 3 and 4``,
/// `) section 1`.
fn cited_sections(after: &str) -> Vec<u32> {
    let rest = after
        .trim_start_matches(['`', ')', ']', '*', '\''])
        .trim_start();
    let Some(rest) = rest
        .strip_prefix("sections ")
        .or_else(|| rest.strip_prefix("section "))
    else {
        return Vec::new();
    };
    let mut numbers = Vec::new();
    let mut rest = rest;
    loop {
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        if digits.is_empty() {
            break;
        }
        numbers.push(digits.parse().expect("digits"));
        rest = &rest[digits.len()..];
        let next = ["and ", ", and ", ", ", " and ", " to ", "-"]
            .iter()
            .find_map(|sep| rest.strip_prefix(sep));
        match next {
            Some(r) if r.starts_with(|c: char| c.is_ascii_digit()) => rest = r,
            _ => break,
        }
    }
    numbers
}

/// Where a document name written in `file` (on a line naming the folders `dirs`) points.
fn resolve_doc(root: &Path, file: &Path, line: &str, name: &str) -> Option<PathBuf> {
    let here = file.parent().expect("a file has a folder");
    let mut candidates = vec![root.join(name), here.join(name)];
    if !name.contains('/') {
        candidates.push(root.join("docs").join(name));
        // "`content/`: ... (with `CREDITS.md`)": a folder named on the same line.
        for word in line.split(|c: char| !is_name_char(c)) {
            if word.ends_with('/') && root.join(word).is_dir() {
                candidates.push(root.join(word).join(name));
            }
        }
    }
    candidates.into_iter().find(|p| p.is_file())
}

#[test]
fn every_referenced_document_and_section_exists() {
    let root = workspace_root();
    let mut problems = Vec::new();
    let mut citations = 0;
    for file in repo_files(&["rs", "wgsl", "md"]) {
        let rel = file
            .strip_prefix(&root)
            .expect("inside the root")
            .display()
            .to_string();
        let lines = prose_lines(&file);
        // Section citations may wrap onto the next comment line, so they are searched in the
        // joined text; each line's names are resolved with that line's folders.
        let mut joined = String::new();
        let mut line_of = Vec::new();
        for (i, l) in lines.iter().enumerate() {
            line_of.push((joined.len(), i));
            joined.push_str(l);
            joined.push(' ');
        }
        for (name, end) in md_names(&joined) {
            let i = line_of
                .iter()
                .rev()
                .find(|(start, _)| *start < end)
                .map_or(0, |(_, i)| *i);
            let Some(target) = resolve_doc(&root, &file, &lines[i], &name) else {
                problems.push(format!("{rel}:{}: {name} does not exist", i + 1));
                continue;
            };
            let cited = cited_sections(&joined[end..]);
            if cited.is_empty() {
                continue;
            }
            let have = sections(&read(&target));
            for n in cited {
                citations += 1;
                if !have.contains(&n) {
                    problems.push(format!(
                        "{rel}:{}: {name} section {n} does not exist (its sections: {have:?})",
                        i + 1
                    ));
                }
            }
        }
        // In a document with numbered sections, "section N" without a document name before it
        // cites that document's own section N.
        let own = if file.extension().is_some_and(|e| e == "md") {
            sections(&read(&file))
        } else {
            BTreeSet::new()
        };
        if !own.is_empty() {
            for (at, _) in joined.match_indices("section") {
                let before = joined[..at].trim_end_matches([' ', '`', ')', ']', '*', '\'', '(']);
                if before.ends_with(".md") || !joined[..at].ends_with([' ', '(']) {
                    continue;
                }
                for n in cited_sections(&joined[at..]) {
                    citations += 1;
                    if !own.contains(&n) {
                        problems.push(format!("{rel}: section {n} does not exist in this file"));
                    }
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "broken document references:\n{}",
        problems.join("\n")
    );
    // The search itself must work: the code cites METHOD.md sections dozens of times.
    assert!(citations >= 40, "only {citations} section citations found");
}

#[test]
fn nothing_refers_outside_the_repository() {
    // Spelt in pieces so that this file does not match itself.
    let forbidden = [concat!("..", "/shared"), concat!("/work", "/shared")];
    let mut hits = Vec::new();
    for file in repo_files(&[
        "rs", "wgsl", "md", "toml", "ron", "txt", "sh", "yml", "yaml",
    ]) {
        for (i, line) in read(&file).lines().enumerate() {
            if forbidden.iter().any(|f| line.contains(f)) {
                hits.push(format!("{}:{}: {}", file.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(
        hits.is_empty(),
        "references to files outside the repository:\n{}",
        hits.join("\n")
    );
}

#[test]
fn the_reference_search_reads_citations_as_written() {
    assert_eq!(cited_sections(" section 5, step 1"), vec![5]);
    assert_eq!(cited_sections("` sections 3 and 4. This"), vec![3, 4]);
    assert_eq!(cited_sections(") section 1: `x`"), vec![1]);
    assert_eq!(cited_sections(" has a table"), Vec::<u32>::new());
    let names = md_names("see docs/METHOD.md section 2 and `README.md`; bench.mdx is not one");
    let names: Vec<&str> = names.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["docs/METHOD.md", "README.md"]);
    assert_eq!(
        sections("# T\n## 1. One\n### 1.1 x\n## 12. Twelve\n## Notes\n"),
        BTreeSet::from([1, 12])
    );
    assert_eq!(
        top_level_keys("material: Preset(name: \"a:b\"),\ndirections: Fibonacci(8),"),
        ["material", "directions"]
    );
}
