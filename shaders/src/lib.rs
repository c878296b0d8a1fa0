//! `lucent-shaders`: the WGSL sources and the one mechanism that composes them.
//!
//! Shared code lives in `wgsl/inc/` (`fresnel`, `bssrdf`, ...); each pass has one file in `wgsl/`.
//! A line of the form `#include "inc/name.wgsl"` is replaced by that file's (recursively composed)
//! text, once per shader: a second include of the same file is dropped, so shared files can
//! include what they need without double definitions. Nothing else is preprocessed.
//!
//! Pass shaders are named by [`Shader`] (generated from the file names), so a misspelt shader
//! does not compile. `inc/constants.wgsl` is not a file: it is generated from [`constants`], the
//! one definition of the integer codes the Rust and WGSL sides share.

pub mod constants;

include!(concat!(env!("OUT_DIR"), "/files.rs"));

/// The include that [`constants::wgsl`] provides.
const CONSTANTS_FILE: &str = "inc/constants.wgsl";

/// The raw text of a WGSL file (`"combine.wgsl"`, `"inc/bssrdf.wgsl"`), if it exists.
pub fn raw(name: &str) -> Option<&'static str> {
    FILES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// A pass shader's text with its includes expanded.
///
/// Panics with a sentence only if an include names a missing file: includes are fixed text,
/// and the test suite composes every shader, so this cannot depend on user input.
pub fn compose(shader: Shader) -> String {
    compose_file(shader.file())
}

fn compose_file(name: &str) -> String {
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
    if name == CONSTANTS_FILE {
        out.push_str(&constants::wgsl());
        return;
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every shader, composed, must parse and validate with naga, so a WGSL error fails
    /// `cargo test` rather than the first run on a GPU.
    #[test]
    fn every_shader_parses_and_validates() {
        assert!(!FILES.is_empty());
        for (name, _) in FILES {
            let source = compose_file(name);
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
        let s = compose(Shader::Combine);
        assert!(!s.contains("#include"));
        assert_eq!(s.matches("fn fresnel_r(").count(), 1);
        assert_eq!(s.matches("struct FrameRaw").count(), 1);
        assert_eq!(s.matches("const OBJECT_TRANSLUCENT: u32 = 1u;").count(), 1);
    }

    /// Every file outside `inc/` is a variant of `Shader` and every variant a file.
    #[test]
    fn shader_variants_name_the_pass_files() {
        let files: Vec<&str> = FILES
            .iter()
            .map(|(n, _)| *n)
            .filter(|n| !n.starts_with("inc/"))
            .collect();
        let variants: Vec<&str> = Shader::ALL.iter().map(|s| s.file()).collect();
        assert_eq!(files, variants);
        assert_eq!(Shader::RadianceGeometry.file(), "radiance_geometry.wgsl");
    }

    /// The generated constants parse as WGSL with the values of the Rust constants, the `u32`
    /// ones and the `f32` ones bit for bit.
    #[test]
    fn constants_reach_wgsl_with_their_values() {
        let module = naga::front::wgsl::parse_str(&constants::wgsl()).expect("constants parse");
        let (mut found, mut found_f32) = (Vec::new(), Vec::new());
        for (_, c) in module.constants.iter() {
            let name = c.name.clone().expect("named");
            match module.global_expressions[c.init] {
                naga::Expression::Literal(naga::Literal::U32(v)) => found.push((name, v)),
                naga::Expression::Literal(naga::Literal::F32(v)) => {
                    found_f32.push((name, v.to_bits()))
                }
                ref e => panic!("{name} is not a u32 or f32 literal: {e:?}"),
            }
        }
        let want: Vec<(String, u32)> = constants::ALL
            .iter()
            .map(|(n, v)| (n.to_string(), *v))
            .collect();
        let want_f32: Vec<(String, u32)> = constants::ALL_F32
            .iter()
            .map(|(n, v)| (n.to_string(), v.to_bits()))
            .collect();
        assert_eq!(found, want);
        assert_eq!(found_f32, want_f32);
        assert!(found.contains(&("EMPTY_TEXEL".to_string(), u32::MAX)));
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
