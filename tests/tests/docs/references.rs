//! References between the repository's files: every Markdown document a `.rs`, `.wgsl` or `.md`
//! file names exists, every section a citation gives is a heading of that document, and nothing
//! refers to files outside the repository.

use super::read;
use lucent_tests::workspace_root;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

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
}
