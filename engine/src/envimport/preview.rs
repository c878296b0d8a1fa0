//! The import's preview: the tone-mapped map, box-filtered to a width, with each light's Voronoi
//! region outlined and each light marked, for checking an import by eye.

use super::map::{EnvMap, Grid, luminance};
use super::voronoi::nearest;
use glam::{DVec3, Vec3};
use lucent_formats::envlights::EnvLight;
use lucent_formats::image::LdrImage;
use rayon::prelude::*;

/// The preview: the tone-mapped map (at most `max_width` wide, box-filtered), each light's
/// Voronoi region outlined in cyan and each light marked by a yellow dot ringed in black.
pub fn preview(map: &EnvMap, lights: &[EnvLight], max_width: usize) -> LdrImage {
    let pw = map.width.min(max_width).max(1);
    let ph = ((map.height * pw) as f64 / map.width as f64)
        .round()
        .max(1.0) as usize;
    // Exposure from a high percentile of luminance, so a sun does not darken the rest.
    let mut ys: Vec<f32> = map
        .pixels
        .iter()
        .step_by((map.pixels.len() / 65536).max(1))
        .map(|p| luminance(p.map(f64::from)) as f32)
        .collect();
    ys.sort_by(f32::total_cmp);
    let p90 = ys.get(ys.len() * 9 / 10).copied().unwrap_or(1.0);
    let exposure = if p90 > 0.0 { 1.0 / p90 } else { 1.0 };
    let tone = lucent_formats::scene::ToneMap::default();
    let mut pixels: Vec<[u8; 3]> = (0..ph)
        .into_par_iter()
        .flat_map_iter(|y| {
            let y0 = y * map.height / ph;
            let y1 = ((y + 1) * map.height / ph).max(y0 + 1);
            (0..pw).map(move |x| {
                let x0 = x * map.width / pw;
                let x1 = ((x + 1) * map.width / pw).max(x0 + 1);
                let mut sum = Vec3::ZERO;
                for yy in y0..y1 {
                    for xx in x0..x1 {
                        sum += Vec3::from(map.pixels[yy * map.width + xx]);
                    }
                }
                let mean = sum / ((y1 - y0) * (x1 - x0)) as f32;
                crate::tonemap::quantise(crate::tonemap::tonemap(mean, exposure, tone))
            })
        })
        .collect();
    let dirs: Vec<DVec3> = lights
        .iter()
        .map(|l| Vec3::from(l.direction).as_dvec3())
        .collect();
    if dirs.is_empty() {
        return LdrImage {
            width: pw,
            height: ph,
            pixels,
        };
    }
    let grid = Grid::new(pw, ph);
    let labels: Vec<usize> = (0..ph * pw)
        .into_par_iter()
        .map(|k| nearest(&dirs, grid.centre(k % pw, k / pw)))
        .collect();
    for y in 0..ph {
        for x in 0..pw {
            let l = labels[y * pw + x];
            // The map wraps around in u, so the right neighbour of the last column is the first.
            let right = labels[y * pw + (x + 1) % pw];
            let down = if y + 1 < ph {
                labels[(y + 1) * pw + x]
            } else {
                l
            };
            if l != right || l != down {
                pixels[y * pw + x] = [0, 255, 255];
            }
        }
    }
    for l in lights {
        let (u, v) = lucent_formats::envlights::direction_to_uv(l.direction);
        let cx = u * pw as f32;
        let cy = v * ph as f32;
        let r = (pw as f32 / 256.0).clamp(3.0, 8.0);
        let reach = (r + 2.0).ceil() as i64;
        for dy in -reach..=reach {
            for dx in -reach..=reach {
                let y = cy as i64 + dy;
                if y < 0 || y >= ph as i64 {
                    continue;
                }
                let x = (cx as i64 + dx).rem_euclid(pw as i64);
                let d = ((dx as f32).powi(2) + (dy as f32).powi(2)).sqrt();
                let k = y as usize * pw + x as usize;
                if d <= r {
                    pixels[k] = [255, 230, 0];
                } else if d <= r + 1.5 {
                    pixels[k] = [0, 0, 0];
                }
            }
        }
    }
    LdrImage {
        width: pw,
        height: ph,
        pixels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lucent_formats::envlights::direction_to_uv;
    use lucent_formats::image::HdrImage;

    #[test]
    fn lights_are_marked_and_regions_outlined() {
        let mut img = HdrImage::new(128, 64);
        for p in &mut img.pixels {
            *p = [0.5, 0.7, 1.0];
        }
        let map = EnvMap::new(img).expect("a valid map");
        let lights: Vec<EnvLight> = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, -0.6, -0.8]]
            .into_iter()
            .map(|direction| EnvLight {
                direction,
                irradiance: [1.0; 3],
            })
            .collect();
        let png = preview(&map, &lights, 2048);
        assert_eq!((png.width, png.height), (128, 64));
        for l in &lights {
            let (u, v) = direction_to_uv(l.direction);
            let x = ((u * 128.0) as usize).min(127);
            let y = ((v * 64.0) as usize).min(63);
            assert_eq!(png.pixels[y * 128 + x], [255, 230, 0], "no marker at {l:?}");
        }
        assert!(png.pixels.contains(&[0, 255, 255]), "no region outline");
        let half = preview(&map, &lights, 64);
        assert_eq!((half.width, half.height), (64, 32));
    }
}
