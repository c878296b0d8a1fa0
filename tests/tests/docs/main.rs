//! The documentation is checked against the code, so that it cannot drift silently:
//!
//! - [`scene_md`]: every ```` ```ron ```` block of `docs/SCENE.md` parses and validates with
//!   `lucent_formats` (whole scenes as written, light lists through the loader, fragments
//!   completed into a small scene), and the examples show every material form, light kind,
//!   direction form, tone map and model; `docs/SCENE.md` names every field and variant of the
//!   scene format in its text or tables (not only in an example), with the list taken from the
//!   source of `formats/src/{scene/types,mesh,material,envlights}.rs`, so a new field fails
//!   here until it is documented; the settings ranges `docs/SCENE.md` gives are the ones the
//!   validator enforces;
//! - [`materials_md`]: `docs/MATERIALS.md` holds every preset with the coefficients the code holds;
//! - [`references`]: every Markdown document that a `.rs`, `.wgsl` or `.md` file of the
//!   repository names exists, and every section a citation "(name) section N" gives is a heading
//!   `## N.` of that document; nothing refers to files outside the repository.

mod materials_md;
mod references;
mod scene_md;

use std::path::Path;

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
