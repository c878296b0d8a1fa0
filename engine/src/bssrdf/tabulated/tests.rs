//! The tabulated model: its file, its build, its energy and profile against independent photon
//! simulations, and its refusals.

use super::*;

fn small_options() -> BuildOptions {
    BuildOptions {
        etas: vec![1.0, 1.3],
        g: vec![0.0, 0.75],
        g_first_s: 1,
        s: vec![0.2, 0.5],
        cos_i: vec![0.5, 1.0],
        radial: 16,
        azimuth: 4,
        photons: 2_000,
        seed: 3,
    }
}

fn small_table() -> Table {
    build(&small_options(), &|_, _| {})
}

#[test]
fn the_file_round_trips_and_damage_is_named() {
    let table = small_table();
    let bytes = encode(&table);
    assert_eq!(decode(&bytes).expect("its own encoding"), table);
    let err = |bytes: &[u8]| decode(bytes).expect_err("damaged");
    assert!(err(&bytes[..bytes.len() - 3]).contains("truncated"));
    assert!(err(b"\x89PNG\r\n\x1a\n....").contains("LUCENTSD"));
    let mut version = bytes.clone();
    version[8] = 9;
    assert!(
        err(&version).contains("format version 9"),
        "{}",
        err(&version)
    );
    let mut flipped = bytes.clone();
    let last_value = bytes.len() - 12;
    flipped[last_value] ^= 0x10;
    assert!(err(&flipped).contains("checksum"), "{}", err(&flipped));
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(err(&longer).contains("after the checksum"));
}

/// The same options give the same bytes, another seed other values.
#[test]
fn building_is_deterministic() {
    let table = small_table();
    assert_eq!(encode(&small_table()), encode(&table));
    let opts = BuildOptions {
        seed: 4,
        ..small_options()
    };
    assert_ne!(build(&opts, &|_, _| {}).values, table.values);
}

/// The shipped file is what `lucent bssrdf --tabulate` writes: its axes are those of
/// `BuildOptions::shipped`, and slices simulated again from its seed and photon count are
/// identical to the stored ones, bit for bit.
#[test]
fn the_shipped_table_is_what_the_build_writes() {
    let table = shipped().expect("the shipped table decodes");
    let opts = BuildOptions::shipped(table.photons);
    assert_eq!(
        (
            &table.etas,
            &table.s,
            &table.cos_i,
            table.radial,
            table.azimuth
        ),
        (&opts.etas, &opts.s, &opts.cos_i, opts.radial, opts.azimuth)
    );
    assert_eq!((&table.g, table.g_first_s), (&opts.g, opts.g_first_s));
    // Moderate albedos (few scattering events per photon), oblique and normal incidence: eta
    // 1.3, s = 0.5, 57 deg; eta 1, s = 0.7, normal; eta 1.3, g = 0.875, s = 0.41, 57 deg.
    for [eta, g, s, cos_i] in [[2, 0, 15, 2], [0, 0, 17, 4], [2, 3, 14, 2]] {
        let node = Node { eta, g, s, cos_i };
        assert_eq!(
            simulate_slice(table, &opts, node),
            table.slice(node),
            "slice {node:?}"
        );
    }
}

/// Where the table reads its `g = 0` slices for every `g` (the albedo nodes before
/// `g_first_s`), the similarity relation holds: the albedo node just before it (`s = 0.16`,
/// `alpha' = 0.974`), simulated at the table's largest `g` (0.984), lets out what its `g = 0` slice
/// does within 2.5 %, at oblique and normal incidence.
#[test]
fn the_similarity_relation_holds_where_the_table_has_no_g_slices() {
    let table = shipped().expect("the shipped table decodes");
    let opts = BuildOptions {
        photons: 10_000,
        ..BuildOptions::shipped(table.photons)
    };
    let s = table.g_first_s - 1;
    let alpha = 1.0 - f64::from(table.s[s]).powi(2);
    for cos_i in [2, 4] {
        let g = Node {
            eta: 2,
            g: table.g.len() - 1,
            s,
            cos_i,
        };
        let forward = simulate_slice(table, &opts, g);
        let isotropic = table.slice(Node { g: 0, ..g });
        let [f, i] =
            [&forward[..], isotropic].map(|v| alpha * slice_plane_integral(table, table.s[s], v));
        eprintln!("{g:?}: g = {} lets out {f:.5}, g = 0 {i:.5}", table.g[g.g]);
        assert!((f / i - 1.0).abs() < 0.025, "{g:?}: {f} vs {i}");
    }
}

/// At 60 deg incidence the table keeps the simulation's asymmetry: binned like
/// `montecarlo::compare` (0.5 to 5 scattering ranges, 30 deg sectors towards and away from the
/// light), every bin is within 10 % (plus four standard errors) of an independent simulation,
/// and the table is closer to it than either dipole.
#[test]
fn oblique_incidence_profile_matches_the_simulation() {
    use crate::bssrdf::montecarlo::{self, McSetup, RANGE_EDGES, SECTOR_DEG};
    let medium = Medium {
        eta: 1.0,
        ..lucent_formats::material::preset("skin1")
            .expect("a preset")
            .medium
    };
    let m = MaterialRaw::new(&medium);
    let slab = Slab::new(shipped().expect("the shipped table"), &m);
    let theta = 60f32.to_radians();
    let wi = Vec3::new(-theta.sin(), 0.0, theta.cos());
    for c in 0..3 {
        let setup = McSetup {
            sigma_a: medium.sigma_a[c] as f64,
            sigma_s: medium.sigma_s[c] as f64,
            g: 0.0,
            eta: 1.0,
            incidence_deg: 60.0,
            photons: 40_000,
            seed: 99 + c as u64,
            edges: RANGE_EDGES
                .iter()
                .map(|e| e / m.sigma_tr[c] as f64)
                .collect(),
            sector: SECTOR_DEG.to_radians(),
        };
        let mc = montecarlo::simulate(&setup);
        let f = |p: Vec3| sd_tabulated(&slab, &m, Vec3::ZERO, Vec3::Z, wi, p, Vec3::Z)[c];
        let bins = |forward: bool| -> Vec<f64> {
            setup
                .edges
                .windows(2)
                .map(|e| montecarlo::model_bin_average(&f, e[0], e[1], setup.sector, forward))
                .collect()
        };
        let table: Vec<f64> = bins(true).into_iter().chain(bins(false)).collect();
        let truth: Vec<f64> = mc.forward.iter().chain(&mc.backward).copied().collect();
        let [df, db, sf, sb] = montecarlo::model_bins(&m, c, &setup);
        let dd: Vec<f64> = df.into_iter().chain(db).collect();
        let sd: Vec<f64> = sf.into_iter().chain(sb).collect();
        let (rt, rd, rs) = (
            montecarlo::rms_relative_error(&table, &truth),
            montecarlo::rms_relative_error(&dd, &truth),
            montecarlo::rms_relative_error(&sd, &truth),
        );
        eprintln!(
            "channel {c}: rms relative error tabulated {rt:.3}, directional {rd:.3}, standard {rs:.3}"
        );
        // Forward (away from the light) is brighter than backward at one range, as simulated.
        assert!(table[2] > table[RANGE_EDGES.len() + 1], "{table:?}");
        assert!(rt < rd && rt < rs, "channel {c}: {rt} {rd} {rs}");
        let errors = mc.forward_err.iter().chain(&mc.backward_err);
        for (k, ((t, m), e)) in table.iter().zip(&truth).zip(errors).enumerate() {
            assert!(
                (t - m).abs() < 4.0 * e + 0.1 * m,
                "channel {c} bin {k}: table {t}, simulation {m} +- {e}"
            );
        }
    }
}

/// Media outside the table are refused naming the field, the value and the range; lookups far
/// outside the table stay finite.
#[test]
fn refusals_and_finite_lookups() {
    use lucent_formats::material::preset;
    let medium = |name: &str| preset(name).expect("a preset").medium;
    // Every preset but spectralon is inside, at its own eta and index-matched.
    for p in lucent_formats::material::PRESETS {
        for eta in [p.medium.eta, 1.0] {
            let m = Medium { eta, ..p.medium };
            let checked = check_medium(&m);
            if p.name == "spectralon" {
                let err = checked.expect_err("albedo 1");
                assert!(
                    err.contains("reduced albedo")
                        && err.contains("= 1 (red")
                        && err.contains("sigma_a = 0: without absorption"),
                    "{err}"
                );
            } else {
                assert!(checked.is_ok(), "{} at eta {eta}: {checked:?}", p.name);
            }
        }
    }
    let err = check_medium(&Medium {
        eta: 1.7,
        ..medium("marble")
    })
    .expect_err("eta 1.7");
    assert!(
        err.contains("eta = 1.7") && err.contains("1 to 1.6"),
        "{err}"
    );
    let mut beyond = medium("cream");
    beyond.sigma_a[0] *= 0.5;
    let err = check_medium(&beyond).expect_err("above the highest node");
    assert!(err.contains("highest albedo node"), "{err}");
    let mut clear = medium("merlot");
    clear.sigma_s = [0.0; 3];
    let err = check_medium(&clear).expect_err("no scattering");
    assert!(err.contains("0 in every channel"), "{err}");
    let skin1 = medium("skin1");
    assert!(check_medium(&skin1).is_ok());
    let table = shipped().expect("the shipped table decodes");
    let limit = table.max_sigma_t_prime();
    let base = Medium { eta: 1.0, ..skin1 };
    let changed = |f: fn(&mut Medium, f32)| {
        let mut m = base;
        f(&mut m, limit);
        m
    };
    for (m, expected) in [
        (
            changed(|m, _| (m.sigma_a[1], m.sigma_s[1]) = (0.0, 0.0)),
            "sigma_a + sigma_s' = 0 (green)",
        ),
        (changed(|m, _| m.g[2] = 1.0), "g = 1 (blue)"),
        (changed(|m, _| m.g[0] = -1.0), "g = -1 (red)"),
        (
            changed(|m, _| m.sigma_s[0] = f32::NAN),
            "sigma_s = NaN (red)",
        ),
        (changed(|m, _| m.eta = f32::NAN), "eta = NaN"),
        (changed(|m, limit| *m = m.scaled(2.0 * limit)), "too dense"),
    ] {
        let err = check_medium(&m).expect_err(expected);
        assert!(err.contains(expected), "{expected}: {err}");
    }
    // Just below the density limit the model is accepted and finite near the point of incidence.
    let sp = base.sigma_s_prime();
    let densest = (0..3).map(|c| base.sigma_a[c] + sp[c]).fold(0.0, f32::max);
    let dense = base.scaled(0.9 * limit / densest);
    assert!(check_medium(&dense).is_ok());
    let m = MaterialRaw::new(&dense);
    let near = Vec3::new(1e-3 * m.z_r[0], 0.0, 0.0);
    let sd = sd_tabulated(
        &Slab::new(shipped().expect("the shipped table"), &m),
        &m,
        Vec3::ZERO,
        Vec3::Z,
        Vec3::Z,
        near,
        Vec3::Z,
    );
    assert!(sd.is_finite() && sd.min_element() > 0.0, "{sd}");
    for (eta, alpha, cos_i, r, phi) in [
        (0.5, 1.5, -1.0, 0.0, f32::NAN),
        (9.0, -2.0, 2.0, f32::INFINITY, 10.0),
        (1.0, 0.5, 1.0, f32::NAN, 0.0),
        (1.0, 0.5, 1.0, 1e-30, 0.0),
    ] {
        let v = table.eval(TableMedium { eta, alpha, g: 0.0 }, cos_i, r, phi);
        assert!(
            v.is_finite() && v >= 0.0,
            "{eta} {alpha} {cos_i} {r} {phi}: {v}"
        );
    }
}

/// Across a slab (x_o on the far face, `n_o = -n_i`) the geometry factor is the ratio of Donner
/// and Jensen's 2005 multipole transmittance (their eq. 10 to 12, 41 dipole pairs here) to the
/// standard dipole's reflectance at the same chord on a plane, within 5 % (the four sources are
/// the multipole's first four terms; those left out are worth up to 3.7 % for potato red, the
/// least absorbing channel, at 2 mean free paths); the dipole alone, without the images at `x_o`,
/// is 10 to 36 % low. On a plane the factor is 1.
#[test]
fn thin_correction_follows_the_multipole_across_a_slab() {
    let medium = Medium {
        eta: 1.0,
        ..lucent_formats::material::preset("potato")
            .expect("a preset")
            .medium
    };
    let m = MaterialRaw::new(&medium);
    let f = |s: f64, d: f64| (1.0 + s * d) * (-s * d).exp() / (d * d * d);
    for c in [0, 2] {
        let (z_r, z_v, s) = (m.z_r[c] as f64, m.z_v[c] as f64, m.sigma_tr[c] as f64);
        let z_b = 0.5 * (z_v - z_r);
        for thickness_mfp in [2.0, 3.0, 5.0] {
            for offset_mfp in [0.0, 1.0] {
                let (d, rho) = (thickness_mfp * z_r, offset_mfp * z_r);
                let mut transmittance = 0.0;
                for i in -20..=20 {
                    let shift = 2.0 * i as f64 * (d + 2.0 * z_b);
                    let (zr_i, zv_i) = (shift + z_r, shift - z_r - 2.0 * z_b);
                    let (dr, dv) = ((rho.hypot(d - zr_i)), rho.hypot(d - zv_i));
                    transmittance += (d - zr_i) * f(s, dr) - (d - zv_i) * f(s, dv);
                }
                let chord = rho.hypot(d);
                let reflectance = z_r * f(s, chord.hypot(z_r)) + z_v * f(s, chord.hypot(z_v));
                let want = transmittance / reflectance;
                let xo = Vec3::new(rho as f32, 0.0, -d as f32);
                let factor = thin_correction(&m, c, &FluxGeometry::new(xo, Vec3::Z, -Vec3::Z));
                let got = ((factor - 1.0) / m.alpha_p[c] + 1.0) as f64;
                eprintln!(
                    "channel {c}, {thickness_mfp} mfp, offset {offset_mfp}: {got:.4}, multipole {want:.4}"
                );
                assert!(
                    (got / want - 1.0).abs() < 0.05,
                    "channel {c}, {thickness_mfp} mfp thick, offset {offset_mfp} mfp: {got} vs {want}"
                );
                let flat = Vec3::new(chord as f32, 0.0, 0.0);
                let one = thin_correction(&m, c, &FluxGeometry::new(flat, Vec3::Z, Vec3::Z));
                assert!((one - 1.0).abs() < 1e-6, "on a plane: {one}");
            }
        }
    }
}

/// A material's slab reads the table's own values ([`Table::eval`] at the material's eta and
/// albedo): at its nodes to rounding, and between them (random points from a tenth
/// of a mean free path to 4 scattering ranges, angles of incidence and azimuths) within a
/// relative RMS of 5 % (0.2 to 2.9 % for these media), the difference of the two interpolations (pointwise they differ by up
/// to a third where a thousandth of the peak lies: the table's bins carry photon noise, and the
/// blend of two albedo nodes' offset radial grids that Table::eval reads is not smooth at the
/// slab's scale), for media on and between the table's albedo and eta nodes, in millimetres and
/// in scene units of 100 mm.
#[test]
fn slabs_read_the_table() {
    use crate::rng::Pcg32;
    use lucent_formats::material::preset;
    let table = shipped().expect("the shipped table");
    let mut media = Vec::new();
    for (name, eta) in [
        ("potato", 1.3),
        ("ketchup", 1.0),
        ("skin1", 1.22),
        ("marble", 1.5),
    ] {
        media.push(Medium {
            eta,
            ..preset(name).expect("a preset").medium
        });
    }
    media.push(media[0].scaled(100.0));
    let mut rng = Pcg32::new(5, 0);
    for medium in &media {
        let m = MaterialRaw::new(medium);
        let slab = Slab::new(table, &m);
        for c in 0..3 {
            let sigma_t_p = 1.0 / m.z_r[c];
            let want = |cos_i: f32, r: f32, phi: f32| {
                sigma_t_p
                    * sigma_t_p
                    * table.eval(
                        TableMedium {
                            eta: m.eta(),
                            alpha: m.alpha_p[c],
                            g: m.g[c],
                        },
                        cos_i,
                        r * sigma_t_p,
                        phi,
                    )
            };
            let got = |cos_i: f32, r: f32, phi: f32| slab.value(c, &Slab::point(cos_i, phi, r));
            let peak = want(1.0, 0.0, 0.0).max(want(0.0, 0.0, 0.0));
            // At the nodes: the centre of radial bin k is where ln r * scale + offset = k + 0.5.
            for k in [0, 7, 20, 33] {
                let r = ((k as f32 + 0.5 - slab.radial_offset[c]) / slab.radial_scale[c]).exp();
                for (cos_i, sector) in [(1.0, 0), (0.4, 3), (0.8, 5), (0.0, 7)] {
                    let phi = (sector as f32 + 0.5) * std::f32::consts::PI
                        / lucent_shaders::constants::SLAB_AZIMUTH as f32;
                    let (g, w) = (got(cos_i, r, phi), want(cos_i, r, phi));
                    assert!(
                        (g - w).abs() <= 1e-3 * w + 1e-7 * peak,
                        "{medium:?} channel {c}, bin {k}, cos_i {cos_i}, phi {phi}: \
                         slab {g}, table {w}"
                    );
                }
            }
            // Between the nodes, from a tenth of a mean free path (closer in, a bin holds fewer
            // photons still): the squared differences summed over points drawn uniformly in the
            // disk, so weighted as the area integral that the renderers take.
            let (near, range) = (0.1 / sigma_t_p, 4.0 / m.sigma_tr[c].max(0.1 * sigma_t_p));
            let (mut diff, mut norm) = (0.0f64, 0.0f64);
            for _ in 0..4000 {
                let r = (near * near + (range * range - near * near).max(0.0) * rng.f32()).sqrt();
                let cos_i = rng.f32();
                let phi = std::f32::consts::PI * rng.f32();
                let (g, w) = (got(cos_i, r, phi) as f64, want(cos_i, r, phi) as f64);
                diff += (g - w) * (g - w);
                norm += w * w;
            }
            let rms = (diff / norm).sqrt();
            eprintln!("{medium:?} channel {c}: relative RMS difference {rms:.4}");
            assert!(rms < 0.05, "{medium:?} channel {c}: {rms}");
        }
    }
}

/// The GPU's slabs: one per distinct translucent material (two objects of one material share it,
/// an opaque object's zeroed material has none), placed side by side in rows, each material's
/// fields naming its own rectangle and radial grid.
#[test]
fn gpu_slabs_are_shared_and_placed() {
    use lucent_formats::material::preset;
    let table = shipped().expect("the shipped table");
    let raw = |name: &str| MaterialRaw::new(&preset(name).expect("a preset").medium);
    let opaque: MaterialRaw = bytemuck::Zeroable::zeroed();
    let mut materials = vec![raw("potato"), opaque, raw("ketchup"), raw("potato")];
    assert_eq!(distinct_materials(&materials), 2);
    let slabs = gpu_slabs(table, &mut materials);
    assert_eq!(slabs.materials, 2);
    assert_eq!(slabs.values.len(), 2 * 8 * MATERIAL_CELLS);
    assert_eq!(materials[1], opaque);
    assert_eq!(materials[0], materials[3]);
    let ketchup = Slab::new(table, &raw("ketchup"));
    assert_eq!(
        (materials[2].slab_scale, materials[2].slab_offset),
        ketchup.gpu_raw(slot_origin(1))
    );
    let cells: Vec<f32> = ketchup.cells.iter().flatten().copied().collect();
    assert_eq!(&slabs.values[8 * MATERIAL_CELLS..], &cells[..]);
    assert_eq!(slot_origin(1), [CELLS_WIDE as u32, 0]);
    assert_eq!(slot_origin(SLABS_PER_ROW), [0, CELLS_HIGH as u32]);
    assert_eq!(texture_size(2), [2 * CELLS_WIDE as u32, CELLS_HIGH as u32]);
    let [w, h] = texture_size(usize::MAX);
    assert!(w as usize <= TEXTURE_MAX && h as usize <= TEXTURE_MAX);
}
