//! `docs/SCENE.md` against the scene format: its examples parse and validate and show every
//! form, its text names every field and variant the source declares, and its settings ranges
//! are the validator's.

use super::{Block, fenced_blocks, read};
use lucent_formats::envlights;
use lucent_formats::scene::{self, Scene};
use lucent_tests::workspace_root;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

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
        if let Some(model) = &s.settings.model {
            note("BssrdfModel", variant(model));
        }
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
            // Two tests read the examples at once: each call writes its own file.
            static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
            let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let file = tmp.join(format!("SCENE.md-line-{}-{call}.ron", b.line));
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
    for f in ["scene/types.rs", "mesh.rs", "material.rs", "envlights.rs"] {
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

#[test]
fn the_fragment_reader_skips_nested_keys_and_strings() {
    assert_eq!(
        top_level_keys("material: Preset(name: \"a:b\"),\ndirections: Fibonacci(8),"),
        ["material", "directions"]
    );
}
