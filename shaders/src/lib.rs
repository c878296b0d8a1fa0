//! `lucent-shaders`: the WGSL sources and the one mechanism that composes them.
//!
//! Shared code lives in `wgsl/inc/` (`fresnel`, `bssrdf`, ...); each pass has one file in `wgsl/`.
//! A line of the form `#include "inc/name.wgsl"` is replaced by that file's (recursively composed)
//! text, once per shader: a second include of the same file is dropped, so shared files can
//! include what they need without double definitions. Nothing else is preprocessed.

include!(concat!(env!("OUT_DIR"), "/files.rs"));

/// The raw text of a WGSL file (`"combine.wgsl"`, `"inc/bssrdf.wgsl"`), if it exists.
pub fn raw(name: &str) -> Option<&'static str> {
    FILES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// A shader's text with its includes expanded.
///
/// Panics with a sentence if the file or an include is missing: shader names are fixed in the
/// code, and the test suite composes every file, so this cannot depend on user input.
pub fn compose(name: &str) -> String {
    let mut seen = Vec::new();
    let mut out = String::new();
    expand(name, &mut seen, &mut out);
    out
}

fn expand(name: &str, seen: &mut Vec<String>, out: &mut String) {
    if seen.iter().any(|s| s == name) {
        return;
    }
    seen.push(name.to_string());
    let text = raw(name).unwrap_or_else(|| panic!("shader file {name} is not in shaders/wgsl"));
    for line in text.lines() {
        match include_target(line) {
            Some(target) => expand(target, seen, out),
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
}

fn include_target(line: &str) -> Option<&str> {
    let rest = line.trim().strip_prefix("#include")?.trim();
    rest.strip_prefix('"')?.strip_suffix('"')
}

/// Names of the pass shaders (files outside `inc/`), which are complete modules.
pub fn passes() -> impl Iterator<Item = &'static str> {
    FILES
        .iter()
        .map(|(n, _)| *n)
        .filter(|n| !n.starts_with("inc/"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every shader, composed, must parse and validate with naga, so a WGSL error fails
    /// `cargo test` rather than the first run on a GPU.
    #[test]
    fn every_shader_parses_and_validates() {
        assert!(!FILES.is_empty());
        for (name, _) in FILES {
            let source = compose(name);
            let module = naga::front::wgsl::parse_str(&source)
                .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)));
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)));
        }
    }

    #[test]
    fn includes_expand_once() {
        // combine.wgsl reaches fresnel.wgsl twice (through lights/shading) and frame.wgsl once.
        let s = compose("combine.wgsl");
        assert!(!s.contains("#include"));
        assert_eq!(s.matches("fn fresnel_r(").count(), 1);
        assert_eq!(s.matches("struct FrameRaw").count(), 1);
    }

    #[test]
    fn include_directive_is_recognised_exactly() {
        assert_eq!(
            include_target(r#"  #include "inc/a.wgsl" "#),
            Some("inc/a.wgsl")
        );
        assert_eq!(include_target(r#"// #include "inc/a.wgsl""#), None);
        assert_eq!(include_target("#include inc/a.wgsl"), None);
    }
}
