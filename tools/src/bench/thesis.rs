//! The thesis's published figures (GTX 780 Ti; METHOD.md section 6), printed next to
//! Lucent's own measurements, and its memory formula.

/// Frame time in ms, potato, one directional light, K = 16, W_s = 512, by N = 1, 10, 50, 100.
pub const BY_N: &[(&str, [f64; 4])] = &[
    ("10^4", [2.1, 5.3, 19.8, 38.2]),
    ("10^5", [12.5, 35.2, 140.6, 275.3]),
    ("10^6", [96.7, 97.7, 128.0, 216.0]),
];
pub const N_VALUES: [u32; 4] = [1, 10, 50, 100];

/// Ketchup, N = 50, K = 16, by W_s = 256, 512, 1024.
pub const BY_WS: &[(&str, [f64; 3])] = &[
    ("10^4", [11.4, 20.0, 39.0]),
    ("10^5", [75.4, 142.1, 299.4]),
    ("10^6", [98.2, 127.0, 258.2]),
];
pub const WS_VALUES: [u32; 3] = [256, 512, 1024];

/// Ketchup, N = 50, W_s = 512, by K = 4, 8, 16, 32.
pub const BY_K: &[(&str, [f64; 4])] = &[
    ("10^4", [6.6, 10.0, 20.1, 42.1]),
    ("10^5", [36.7, 70.1, 143.0, 306.2]),
    ("10^6", [32.5, 55.8, 128.3, 363.5]),
];
pub const K_VALUES: [u32; 4] = [4, 8, 16, 32];

/// The thesis's stated memory, `4 {[(4 + 4) 4/3 + 1] K W_s^2 + 7 L W_l^2}` bytes: two RGBA float
/// maps with 3 mip levels (the 4/3) plus a depth per radiance texel, and 7 floats per light texel.
pub fn memory_bytes(k: u32, ws: u32, lights: u32, wl: u32) -> f64 {
    let ws2 = (ws as f64).powi(2);
    let wl2 = (wl as f64).powi(2);
    4.0 * ((8.0 * 4.0 / 3.0 + 1.0) * k as f64 * ws2 + 7.0 * lights as f64 * wl2)
}

/// Looks a thesis figure up for a model class and a parameter value.
pub fn lookup<const C: usize>(
    table: &[(&str, [f64; C])],
    values: &[u32; C],
    class: &str,
    v: u32,
) -> Option<f64> {
    let row = table.iter().find(|(c, _)| *c == class)?;
    let i = values.iter().position(|&x| x == v)?;
    Some(row.1[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_formula_gives_the_thesis_figure_of_193_mib() {
        let mib = memory_bytes(16, 512, 1, 512) / (1024.0 * 1024.0);
        assert!((mib - 193.5).abs() < 0.5, "{mib}");
    }
}
