//! The radiance-map atlas: how many texels each radiance layer gets (its tile) and where the
//! tiles lie in the pages of one texture array, so that no binding grows with the object count
//! beyond what the device allows, and the maps of a frame stay within a memory budget.
//!
//! **Density.** Under `MapDensity::Screen` an object's radiance maps have one texel size `t`
//! for all its layers: about one screen pixel at the object's distance from the camera (the
//! combination pass reads them with bilinear taps, so finer texels than the pixels they are
//! seen in buy nothing), but at least [`MIN_OBJECT_TEXELS`] across the object (small on screen,
//! its maps still carry light between its parts), and coarse enough that no map is wider than
//! W_s. A fixed layer's tile
//! covers the object's outline seen along its direction (`ObjectMaps::outlines`), not its
//! bounding sphere, which for a bunny is a third of the texels. The camera layer gets a square
//! tile as wide as the object; its view uses what of it the object's screen rectangle needs.
//!
//! **Ladder and hysteresis.** `t` is one of `2^(level / 4)` world units (steps of 19 %), and an
//! object keeps its level while the wanted one stays within one step of it: a camera that moves
//! changes the maps (and restarts their refinement) only once the object's size on screen has
//! changed by 19 to 41 % (two steps of the ladder, less the rounding), not every frame.
//!
//! **Budget.** If the maps of the frame (the light maps, given, plus the atlas) exceed the
//! budget, every object's level is raised by the same number of steps (each halves the texels
//! per two steps) until they fit; an object keeps at least [`MIN_TILE`] texels a side. A frame
//! that does not fit even then is an error naming the objects that take the most.
//!
//! **Packing.** Tiles are sorted by height and laid in shelves (rows) across square pages of one
//! texture array; the page side is chosen among multiples of 8 to waste the fewest texels.

/// Bytes per radiance-map texel: its geometry (`R32Uint`: depth and normal) and its running
/// mean (two `R32Uint` words: RGB and the in-use flag).
pub const TEXEL_BYTES: u64 = 12;
/// Bytes per texel of the scratch target the geometry pass renders each tile into before it is
/// copied into the atlas (`R32Uint` geometry and `Depth32Float`).
pub const SCRATCH_TEXEL_BYTES: u64 = 8;
/// Smallest tile side, in texels.
pub const MIN_TILE: u32 = 8;
/// Texel-size steps per octave of the ladder.
const STEPS_PER_OCTAVE: f32 = 4.0;

/// One radiance layer's rectangle in the atlas.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tile {
    pub page: u32,
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

/// Where every radiance layer's tile lies: `tiles[layer]`, in pages of `page_size` texels a side.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Atlas {
    pub page_size: u32,
    pub pages: u32,
    pub tiles: Vec<Tile>,
}

impl Atlas {
    /// Texels of all pages.
    pub fn texels(&self) -> u64 {
        self.pages as u64 * self.page_size as u64 * self.page_size as u64
    }

    /// The widest or tallest tile.
    pub fn largest_side(&self) -> u32 {
        self.tiles
            .iter()
            .map(|t| t.width.max(t.height))
            .max()
            .unwrap_or(MIN_TILE)
    }

    /// Bytes of the pages and of the geometry pass's scratch target.
    pub fn bytes(&self) -> u64 {
        let side = self.largest_side() as u64;
        self.texels() * TEXEL_BYTES + side * side * SCRATCH_TEXEL_BYTES
    }
}

/// The device's bounds on the atlas: the largest page side and the most pages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PageLimits {
    pub max_side: u32,
    pub max_pages: u32,
}

/// Packs tiles of the given (width, height) into as few texels as it can: shelves of tiles
/// sorted by height, over pages whose side is the one (a multiple of 8, at least the largest
/// tile, at most 4096 and the device's limit) that needs the fewest texels in all. `None` when
/// no page side holds them within the device's page count.
pub fn pack(sizes: &[(u32, u32)], limits: PageLimits) -> Option<Atlas> {
    let largest = sizes
        .iter()
        .map(|&(w, h)| w.max(h))
        .max()
        .unwrap_or(MIN_TILE)
        .max(1);
    let mut order: Vec<usize> = (0..sizes.len()).collect();
    order.sort_by_key(|&i| {
        (
            std::cmp::Reverse(sizes[i].1),
            std::cmp::Reverse(sizes[i].0),
            i,
        )
    });
    let first = largest.next_multiple_of(8);
    let last = limits.max_side.min(4096).max(first);
    let mut best: Option<Atlas> = None;
    for page_size in (first..=last).step_by(8) {
        if page_size > limits.max_side {
            break;
        }
        let Some(atlas) = shelves(sizes, &order, page_size) else {
            continue;
        };
        if atlas.pages > limits.max_pages {
            continue;
        }
        if best
            .as_ref()
            .is_none_or(|b| (atlas.texels(), atlas.pages) < (b.texels(), b.pages))
        {
            best = Some(atlas);
        }
    }
    best
}

/// Shelf packing of the tiles in `order` into pages of `page_size`.
fn shelves(sizes: &[(u32, u32)], order: &[usize], page_size: u32) -> Option<Atlas> {
    let mut tiles = vec![
        Tile {
            page: 0,
            x: 0,
            y: 0,
            width: 0,
            height: 0,
        };
        sizes.len()
    ];
    let (mut page, mut x, mut y, mut shelf) = (0u32, 0u32, 0u32, 0u32);
    for &i in order {
        let (w, h) = sizes[i];
        if w > page_size || h > page_size {
            return None;
        }
        if x + w > page_size {
            x = 0;
            y += shelf;
            shelf = 0;
        }
        if y + h > page_size {
            page += 1;
            x = 0;
            y = 0;
            shelf = 0;
        }
        tiles[i] = Tile {
            page,
            x,
            y,
            width: w,
            height: h,
        };
        x += w;
        shelf = shelf.max(h);
    }
    Some(Atlas {
        page_size,
        pages: if sizes.is_empty() { 1 } else { page + 1 },
        tiles,
    })
}

/// What the sizing needs of one translucent object.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectMaps {
    pub name: String,
    /// World units per screen pixel at the object's distance from the camera.
    pub pixel: f32,
    /// Width and height, in world units, of the object's outline seen along each of its K
    /// directions (the fixed layers' views).
    pub outlines: Vec<(f32, f32)>,
    /// The object's diameter in world units: the side of its camera layer's tile.
    pub diameter: f32,
}

/// The world size of a texel at a ladder level.
pub fn texel_at(level: i32) -> f32 {
    (level as f32 / STEPS_PER_OCTAVE).exp2()
}

/// The ladder level nearest to a texel size.
fn level_of(texel: f32) -> i32 {
    (texel.max(1e-30).log2() * STEPS_PER_OCTAVE).round() as i32
}

/// Texels a map side has beyond the outline, on both sides together: the combination's
/// bilinear taps at a silhouette read one texel outside it.
const MARGIN: u32 = 2;

/// The first level at which a length of `extent` takes at most `max_side` texels.
fn level_fitting(extent: f32, max_side: u32) -> i32 {
    let t = extent / max_side.saturating_sub(MARGIN).max(1) as f32;
    let mut level = (t.max(1e-30).log2() * STEPS_PER_OCTAVE).floor() as i32;
    while (extent / texel_at(level)).ceil() as u32 + MARGIN > max_side {
        level += 1;
    }
    level
}

/// The tile side that holds `extent` at `texel`, with the margin.
pub fn side(extent: f32, texel: f32, max_side: u32) -> u32 {
    ((extent / texel).ceil() as u32 + MARGIN).clamp(MIN_TILE, max_side)
}

/// Texels across an object's widest outline that its maps keep however small it is on screen
/// (unless the budget needs fewer): the maps carry light from one part of the object to another
/// (a back-lit ear, a thin fin), whose shape they must resolve whatever the image's resolution.
pub const MIN_OBJECT_TEXELS: f32 = 128.0;

impl ObjectMaps {
    /// The level the object wants: one screen pixel, or finer where that leaves fewer than
    /// [`MIN_OBJECT_TEXELS`] across the object, unless a map would be wider than `max_side`.
    fn wanted_level(&self, max_side: u32) -> i32 {
        let widest = self
            .outlines
            .iter()
            .fold(self.diameter, |m, &(w, h)| m.max(w).max(h));
        level_of(self.pixel)
            .min(level_of(widest / MIN_OBJECT_TEXELS))
            .max(level_fitting(widest, max_side))
    }

    /// The tiles of the fixed layers and of the camera layer at texel size `texel`.
    fn tiles(&self, texel: f32, max_side: u32) -> (Vec<(u32, u32)>, (u32, u32)) {
        let fixed = self
            .outlines
            .iter()
            .map(|&(w, h)| (side(w, texel, max_side), side(h, texel, max_side)))
            .collect();
        let c = side(self.diameter, texel, max_side);
        (fixed, (c, c))
    }

    /// The level at which every side is at its smallest.
    fn coarsest_level(&self) -> i32 {
        let widest = self
            .outlines
            .iter()
            .fold(self.diameter, |m, &(w, h)| m.max(w).max(h));
        level_fitting(widest, MIN_TILE)
    }
}

/// What the sizing is asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct MapRequest {
    /// The translucent objects, in layer order.
    pub objects: Vec<ObjectMaps>,
    /// W_s.
    pub max_side: u32,
    /// The budget for all maps, and what the light maps already take of it, in bytes.
    pub budget: u64,
    pub light_map_bytes: u64,
    pub limits: PageLimits,
}

/// The radiance maps of a frame: each object's texel size and the atlas of all layers (the
/// fixed layers of every object in order, then every object's camera layer).
#[derive(Debug, Clone, PartialEq)]
pub struct MapLayout {
    /// What it was made for.
    pub request: MapRequest,
    /// Each object's level before the budget: the hysteresis compares the next frame's with it.
    pub wanted: Vec<i32>,
    /// Each object's texel size in world units.
    pub texels: Vec<f32>,
    pub atlas: Atlas,
}

fn mib(bytes: u64) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

/// A byte count for a message: MiB, or KiB below one MiB.
fn show_bytes(bytes: u64) -> String {
    if bytes >= 1 << 20 {
        format!("{:.1} MiB", mib(bytes))
    } else {
        format!("{:.0} KiB", bytes as f64 / 1024.0)
    }
}

impl MapLayout {
    /// Sizes and packs the maps of `request`; `previous` is the last frame's layout, whose
    /// levels are kept while the wanted ones stay within a step of them (and which is returned
    /// as it is when nothing changed).
    pub fn new(request: MapRequest, previous: Option<&MapLayout>) -> Result<MapLayout, String> {
        let n = request.objects.len();
        let mut wanted: Vec<i32> = request
            .objects
            .iter()
            .map(|o| o.wanted_level(request.max_side))
            .collect();
        if let Some(p) = previous.filter(|p| p.wanted.len() == n) {
            let near = p
                .wanted
                .iter()
                .zip(&wanted)
                .all(|(a, b)| (a - b).abs() <= 1);
            if near {
                if p.request == request {
                    return Ok(p.clone());
                }
                wanted.clone_from(&p.wanted);
            }
        }
        let avail = request.budget.saturating_sub(request.light_map_bytes);
        let coarsest = request
            .objects
            .iter()
            .zip(&wanted)
            .map(|(o, &w)| o.coarsest_level() - w)
            .max()
            .unwrap_or(0)
            .max(0);
        // A first guess of the steps the budget needs from the tiles' own area (packing only
        // adds to it), then one step at a time.
        let at = |extra: i32| {
            let levels: Vec<i32> = wanted.iter().map(|w| w + extra).collect();
            let texels: Vec<f32> = levels.iter().map(|&l| texel_at(l)).collect();
            let mut fixed = Vec::new();
            let mut camera = Vec::new();
            for (o, &t) in request.objects.iter().zip(&texels) {
                let (f, c) = o.tiles(t, request.max_side);
                fixed.extend(f);
                camera.push(c);
            }
            fixed.extend(camera);
            (texels, fixed)
        };
        let (_, sizes) = at(0);
        let area: u64 = sizes.iter().map(|&(w, h)| w as u64 * h as u64).sum();
        let mut extra = if area * TEXEL_BYTES > avail && avail > 0 {
            let ratio = (area * TEXEL_BYTES) as f64 / avail as f64;
            ((ratio.log2() * 2.0).floor() as i32).clamp(0, coarsest)
        } else {
            0
        };
        loop {
            let (texels, sizes) = at(extra);
            if let Some(atlas) = pack(&sizes, request.limits)
                && atlas.bytes() <= avail
            {
                return Ok(MapLayout {
                    request,
                    wanted,
                    texels,
                    atlas,
                });
            }
            if extra >= coarsest {
                return Err(Self::too_large(&request, &sizes, avail));
            }
            extra += 1;
        }
    }

    /// `layers` maps of `side` x `side` texels each (`MapDensity::Uniform`), one per page.
    pub fn uniform(layers: usize, side: u32, limits: PageLimits) -> Result<MapLayout, String> {
        let tile = |page| Tile {
            page,
            x: 0,
            y: 0,
            width: side,
            height: side,
        };
        if layers as u64 > limits.max_pages as u64 {
            return Err(format!(
                "the translucent objects need {layers} radiance-map layers in all (their K and \
                 one camera layer each), more than this adapter's {} texture layers; lower K or \
                 use map_density: Screen",
                limits.max_pages
            ));
        }
        if side > limits.max_side {
            return Err(format!(
                "radiance_size = {side} exceeds this adapter's largest texture ({} texels)",
                limits.max_side
            ));
        }
        Ok(MapLayout {
            request: MapRequest {
                objects: Vec::new(),
                max_side: side,
                budget: 0,
                light_map_bytes: 0,
                limits,
            },
            wanted: Vec::new(),
            texels: Vec::new(),
            atlas: Atlas {
                page_size: side,
                pages: (layers as u32).max(1),
                tiles: (0..layers as u32).map(tile).collect(),
            },
        })
    }

    /// The error of a frame whose maps do not fit at the coarsest density.
    fn too_large(request: &MapRequest, coarsest: &[(u32, u32)], avail: u64) -> String {
        let k_total: usize = request.objects.iter().map(|o| o.outlines.len()).sum();
        let mut per_object: Vec<(u64, &str)> = request
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let first: usize = request.objects[..i].iter().map(|o| o.outlines.len()).sum();
                let fixed: u64 = coarsest[first..first + o.outlines.len()]
                    .iter()
                    .map(|&(w, h)| w as u64 * h as u64)
                    .sum();
                let (cw, ch) = coarsest[k_total + i];
                (
                    (fixed + cw as u64 * ch as u64) * TEXEL_BYTES,
                    o.name.as_str(),
                )
            })
            .collect();
        per_object.sort_by_key(|p| std::cmp::Reverse(p.0));
        let named: Vec<String> = per_object
            .iter()
            .take(3)
            .map(|(b, name)| format!("\"{name}\" {}", show_bytes(*b)))
            .collect();
        let need: u64 = per_object.iter().map(|p| p.0).sum();
        if avail == 0 {
            return format!(
                "the light maps alone take {:.1} MiB, more than the map budget of {:.0} MiB; \
                 lower light_size or raise map_budget_mib",
                mib(request.light_map_bytes),
                mib(request.budget)
            );
        }
        format!(
            "the radiance maps of {} translucent objects need at least {:.1} MiB at the coarsest \
             density ({} texels a side), more than the {:.1} MiB the map budget of {:.0} MiB \
             leaves beside {:.1} MiB of light maps (largest: {}); raise map_budget_mib, lower \
             their K or light_size, or make fewer objects translucent",
            request.objects.len(),
            mib(need),
            MIN_TILE,
            mib(avail),
            mib(request.budget),
            mib(request.light_map_bytes),
            named.join(", ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: PageLimits = PageLimits {
        max_side: 8192,
        max_pages: 256,
    };

    fn overlaps(a: &Tile, b: &Tile) -> bool {
        a.page == b.page
            && a.x < b.x + b.width
            && b.x < a.x + a.width
            && a.y < b.y + b.height
            && b.y < a.y + a.height
    }

    #[test]
    fn packed_tiles_keep_their_sizes_lie_inside_their_page_and_never_overlap() {
        let mut sizes = Vec::new();
        for i in 0..90u32 {
            sizes.push((8 + (i * 37) % 200, 8 + (i * 53) % 170));
        }
        let atlas = pack(&sizes, LIMITS).expect("fits");
        for (t, &(w, h)) in atlas.tiles.iter().zip(&sizes) {
            assert_eq!((t.width, t.height), (w, h));
            assert!(t.x + t.width <= atlas.page_size && t.y + t.height <= atlas.page_size);
            assert!(t.page < atlas.pages);
        }
        for (i, a) in atlas.tiles.iter().enumerate() {
            for b in &atlas.tiles[i + 1..] {
                assert!(!overlaps(a, b), "{a:?} overlaps {b:?}");
            }
        }
        // Shelves of height-sorted tiles waste little: within 40 % of the tiles' own area.
        let area: u64 = sizes.iter().map(|&(w, h)| w as u64 * h as u64).sum();
        assert!(
            atlas.texels() as f64 <= 1.4 * area as f64,
            "{} vs {area}",
            atlas.texels()
        );
    }

    #[test]
    fn equal_square_tiles_pack_without_waste() {
        let atlas = pack(&[(512, 512); 17], LIMITS).unwrap();
        assert_eq!(atlas.texels(), 17 * 512 * 512);
        let atlas = pack(&vec![(128, 128); 16 * 17], LIMITS).unwrap();
        assert_eq!(atlas.texels(), 16 * 17 * 128 * 128);
    }

    #[test]
    fn the_device_limits_bound_the_pages() {
        let small = PageLimits {
            max_side: 1024,
            max_pages: 2,
        };
        assert!(pack(&[(512, 512); 8], small).is_some());
        assert!(pack(&[(512, 512); 9], small).is_none());
        assert!(pack(&[(2048, 8)], small).is_none());
    }

    fn ball(name: &str, pixel: f32, diameter: f32, k: usize) -> ObjectMaps {
        ObjectMaps {
            name: name.into(),
            pixel,
            outlines: vec![(diameter, diameter); k],
            diameter,
        }
    }

    fn request(objects: Vec<ObjectMaps>, budget_mib: u64) -> MapRequest {
        MapRequest {
            objects,
            max_side: 512,
            budget: budget_mib << 20,
            light_map_bytes: 6 << 20,
            limits: LIMITS,
        }
    }

    #[test]
    fn a_texel_is_about_a_screen_pixel_and_no_map_is_wider_than_w_s() {
        // 2 units wide, 0.01 units a pixel: about 200 texels (within the ladder's 9 %).
        let m = MapLayout::new(request(vec![ball("a", 0.01, 2.0, 4)], 1024), None).unwrap();
        let side = m.atlas.tiles[0].width as f32;
        assert!((side / 200.0 - 1.0).abs() < 0.1, "{side}");
        // Far away (20 pixels wide): still about MIN_OBJECT_TEXELS across.
        let m = MapLayout::new(request(vec![ball("a", 0.1, 2.0, 4)], 1024), None).unwrap();
        let side = m.atlas.tiles[0].width as f32;
        assert!((side / MIN_OBJECT_TEXELS - 1.0).abs() < 0.12, "{side}");
        // Very close to the camera: capped at W_s, within a step of the ladder (19 %).
        let m = MapLayout::new(request(vec![ball("a", 1e-4, 2.0, 4)], 1024), None).unwrap();
        assert!(m.atlas.tiles.iter().all(|t| t.width <= 512));
        assert!(
            m.atlas.tiles.iter().any(|t| t.width as f32 > 512.0 / 1.19),
            "{:?}",
            m.atlas
        );
    }

    #[test]
    fn the_budget_coarsens_every_object_alike_and_is_kept() {
        let objects: Vec<ObjectMaps> = (0..16)
            .map(|i| ball(&format!("b{i}"), 0.004, 2.0, 16))
            .collect();
        let loose = MapLayout::new(request(objects.clone(), 4096), None).unwrap();
        let tight = MapLayout::new(request(objects, 96), None).unwrap();
        assert!(
            tight.atlas.bytes() + (6 << 20) <= 96 << 20,
            "{}",
            tight.atlas.bytes()
        );
        assert!(tight.atlas.texels() < loose.atlas.texels());
        assert!(tight.texels.windows(2).all(|w| w[0] == w[1]));
    }

    #[test]
    fn small_moves_of_the_camera_keep_the_layout() {
        let first = MapLayout::new(request(vec![ball("a", 0.01, 2.0, 8)], 1024), None).unwrap();
        // 10 % closer: within a step of the ladder, so nothing changes.
        let closer =
            MapLayout::new(request(vec![ball("a", 0.009, 2.0, 8)], 1024), Some(&first)).unwrap();
        assert_eq!(closer.atlas, first.atlas);
        // Twice as close: finer maps.
        let near =
            MapLayout::new(request(vec![ball("a", 0.005, 2.0, 8)], 1024), Some(&first)).unwrap();
        assert!(near.atlas.texels() > 3 * first.atlas.texels());
    }

    #[test]
    fn a_scene_that_cannot_fit_names_its_largest_objects() {
        let objects: Vec<ObjectMaps> = (0..64)
            .map(|i| ball(&format!("b{i}"), 0.001, 2.0, 64))
            .collect();
        let e = MapLayout::new(request(objects, 8), None).unwrap_err();
        assert!(e.contains("map_budget_mib") && e.contains("\"b0\""), "{e}");
        let e = MapLayout::new(request(vec![ball("a", 0.01, 2.0, 4)], 4), None).unwrap_err();
        assert!(e.contains("light maps alone"), "{e}");
    }
}
