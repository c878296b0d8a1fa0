//! glTF files whose fields are out of range or whose buffers lie outside their folder: the
//! messages name the field the file has, and no file outside the folder is read. The helpers
//! are the parent's.

use super::*;

#[test]
fn messages_name_the_field_the_file_has() {
    let f = Folder::new("fields");
    let good = gltf_text();
    let light = good.replace(r#"{"light": 1}"#, r#"{"light": -1}"#);
    check_fails(
        &f,
        "minus.gltf",
        &light,
        &[
            "node 6 \"bulb\"",
            "KHR_lights_punctual.light = -1",
            "0 to 1",
        ],
    );
    let cam = r#"{"name": "cam", "camera": 0, "translation": [0.0, 0.5, 4.0]}"#;
    let sun = r#"{"name": "sun", "rotation": [-0.5, 0.0, 0.0, 0.8660254]"#;
    for (name, from, to, expect) in [
        (
            "camscale.gltf",
            cam,
            r#"{"name": "cam", "camera": 0, "translation": [0.0, 0.5, 4.0], "scale": [0, 0, 0]}"#,
            &["node 4 \"cam\": scale (0, 0, 0) leaves camera 0"][..],
        ),
        (
            "sunscale.gltf",
            sun,
            r#"{"name": "sun", "rotation": [-0.5, 0.0, 0.0, 0.8660254], "scale": [0, 0, 0]"#,
            &["node 5 \"sun\": scale (0, 0, 0) leaves directional light 0"],
        ),
        (
            "huge.gltf",
            cam,
            r#"{"name": "cam", "camera": 0, "translation": [0.0, 0.5, 4.0], "scale": [1e30, 1, 1]}"#,
            &["node 4 \"cam\": scale (1e30, 1, 1)", "within 1e7"],
        ),
        (
            "quat.gltf",
            sun,
            r#"{"name": "sun", "rotation": [-0.5, 0.0, 0.0, 0.5]"#,
            &["node 5 \"sun\": rotation (-0.5, 0, 0, 0.5) is not a unit quaternion"],
        ),
    ] {
        let text = good.replace(from, to);
        assert_ne!(text, good, "{name}");
        check_fails(&f, name, &text, expect);
        let path = f.dir.join(name);
        let o = lucent(&[&"check", &path]);
        assert!(
            !o.stderr.contains("camera: up") && !o.stderr.contains("direction (0, 0, 0)"),
            "{}",
            o.stderr
        );
    }
    for aspect in ["0", "-1.5", "1e-30", "1e30"] {
        let text = good.replace(
            r#""aspectRatio": 1.0"#,
            &format!(r#""aspectRatio": {aspect}"#),
        );
        let name = format!("aspect{aspect}.gltf");
        check_fails(
            &f,
            &name,
            &text,
            &["camera 0: aspectRatio = ", "0.001 to 32"],
        );
    }
    // A mesh under a zero scale is kept, with a warning that it covers nothing.
    let flat = good.replace(r#""scale": [0.5, 0.3, 0.4]"#, r#""scale": [0.0, 0.0, 0.0]"#);
    let path = f.write("flat.gltf", flat);
    let o = lucent(&[&"check", &path]);
    assert!(o.ok, "{}", o.stderr);
    assert!(
        o.stdout
            .contains("warning: object \"slab\": all 12 triangles of mesh")
            && o.stdout.contains("the object covers no pixel"),
        "{}",
        o.stdout
    );
}

#[test]
fn buffers_are_read_from_the_files_folder_only() {
    let f = Folder::new("uris");
    let inner = f.dir.join("scene");
    std::fs::create_dir_all(inner.join("x")).unwrap();
    let text = gltf_text();
    let start = text.find(r#""uri": ""#).unwrap() + r#""uri": ""#.len();
    let end = start + text[start..].find('"').unwrap();
    let data = text[start..end]
        .strip_prefix("data:application/octet-stream;base64,")
        .unwrap();
    let bytes = decode_base64(data);
    let secret = f.write("secret.bin", &bytes);
    std::fs::write(inner.join("here.bin"), &bytes).unwrap();
    std::os::unix::fs::symlink(&secret, inner.join("link.bin")).unwrap();
    let with_uri = |name: &str, uri: &str| {
        let path = inner.join(name);
        std::fs::write(&path, format!("{}{uri}{}", &text[..start], &text[end..])).unwrap();
        path
    };
    let here = with_uri("here.gltf", "here.bin");
    assert!(lucent(&[&"check", &here]).ok);
    let size = bytes.len().to_string();
    for (name, uri, how) in [
        ("abs.gltf", secret.to_str().unwrap(), "is an absolute path"),
        (
            "up.gltf",
            "../secret.bin",
            "leads out of the folder through `..`",
        ),
        (
            "deep.gltf",
            "x/../../secret.bin",
            "leads out of the folder through `..`",
        ),
        (
            "link.gltf",
            "link.bin",
            "leads out of the folder through a symbolic link",
        ),
    ] {
        let path = with_uri(name, uri);
        let o = lucent(&[&"check", &path]);
        assert!(!o.ok, "{name} was accepted");
        for e in [name, how, "LUCENT_GLTF_ALLOW_OUTSIDE=1"] {
            assert!(
                o.stderr.contains(e),
                "{name}: `{e}` missing from\n{}",
                o.stderr
            );
        }
        assert!(
            !o.stderr.contains(&size),
            "{name} shows the size: {}",
            o.stderr
        );
        let allowed = common::run_lucent_with(
            &[&"check", &path],
            &[("LUCENT_GLTF_ALLOW_OUTSIDE", "1")],
            Duration::from_secs(300),
        );
        assert!(allowed.ok, "{name} with the variable: {}", allowed.stderr);
    }
}

/// Decodes standard base64 with padding (the inverse of the generator's encoder).
fn decode_base64(text: &str) -> Vec<u8> {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let value = |c: u8| ABC.iter().position(|&a| a == c).unwrap() as u32;
    let mut out = Vec::new();
    for chunk in text.as_bytes().chunks(4) {
        let n = chunk
            .iter()
            .enumerate()
            .filter(|&(_, &c)| c != b'=')
            .fold(0, |n, (k, &c)| n | value(c) << (18 - 6 * k));
        let bytes = chunk.iter().filter(|&&c| c != b'=').count() - 1;
        out.extend(n.to_be_bytes()[1..1 + bytes].iter());
    }
    out
}
