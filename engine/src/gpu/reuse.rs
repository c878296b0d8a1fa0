//! Temporal reuse: how much of the radiance maps' running mean a frame keeps when lights or
//! objects moved since the last one, instead of restarting it.
//!
//! After a change the running mean `m' = m + (x - m) / (n + 1)` goes on from `n = h` frames
//! (the history kept) rather than from 0: the new frames weigh at least `1 / (h + 1)` each, so
//! the mean forgets the old state within a few times `h` frames (an exponential moving average
//! while the motion lasts) and, once the scene stands still again, converges to the new state's
//! mean as `n` grows, as after a restart. What a kept history costs is lag: while a texel's
//! radiance drifts by a fraction `r` per frame, the mean trails it by about `h r`. So the history
//! kept is the most frames whose lag stays within [`REUSE_LAG`], `h = REUSE_LAG / r`, at most the
//! scene's `settings.history`, with `r` the largest relative change any texel may see
//! ([`motion`], a turn weighted by [`TURN_WEIGHT`]): 0 (a restart) for changes the running
//! mean cannot carry over at all.
//!
//! Per texel, a texel that held no radiance before (uncovered by the move) starts afresh
//! (`accumulate.wgsl`).

use super::raw::{LightRaw, ObjectRaw, ViewRaw};
use super::scene::SceneRaw;
use glam::{Mat4, Vec3, Vec4Swizzles};
use lucent_shaders::constants::LIGHT_DIRECTIONAL;

/// The relative change of a texel's radiance the kept history may trail by (see the module
/// header): 5 %, below what a viewer notices of a moving shade.
pub const REUSE_LAG: f32 = 0.05;

/// How much more a turn (a light's, or an object's own rotation) changes what texels see than
/// its angle says: it moves shadows and the lit side across the surfaces (a shadow by the
/// occluder's distance times the angle), which a kept history trails. Measured with the motion
/// table of `lucent bench` (a light orbiting the `shadow` scene at 0.5 degrees a frame, N = 8):
/// even one kept frame costs more than its noise saves there, so with [`MIN_KEPT`] a turn of
/// more than about 0.04 degrees a frame keeps nothing.
pub const TURN_WEIGHT: f32 = 20.0;

/// The fewest frames worth keeping: a history of `h` frames leaves the moving mean
/// `1 / (2 h + 1)` of a frame's variance for a lag of `h` frames, and below 4 frames the lag
/// costs more than the noise saved (measured with the motion table: the ball sliding by 2 % of
/// its radius a frame kept 2 frames and was 0.95x a restart's error against 0.85x without them).
pub const MIN_KEPT: u32 = 4;

/// The frames of history kept after a change of relative size `rate` per frame (at most
/// `history`, and never more than the `accumulated` frames there are; 0 where the lag allows
/// fewer than [`MIN_KEPT`]).
pub fn kept_history(rate: f32, history: u32, accumulated: u32) -> u32 {
    let by_lag = if rate > 0.0 {
        (REUSE_LAG / rate).floor().min(u32::MAX as f32) as u32
    } else {
        u32::MAX
    };
    if by_lag < MIN_KEPT {
        return 0;
    }
    by_lag.min(history).min(accumulated)
}

/// The largest relative change of radiance a texel may see between the tables `old` and `new`
/// (radians of a light's or an object's turn, an object's move over its radius, a light's
/// relative change of strength, how far the fixed layers' texels moved on the surface), or
/// `None` where the change is not a motion: the tables' shapes, an object's kind, material,
/// texture or fixed layers' tiles, a light's kind or map layers.
pub fn motion(old: &SceneRaw, new: &SceneRaw) -> Option<f32> {
    let same_shape = old.objects.len() == new.objects.len()
        && old.lights.len() == new.lights.len()
        && old.views.len() == new.views.len()
        && old.layers == new.layers
        && old.first_camera_layer == new.first_camera_layer
        && old.first_layer_view == new.first_layer_view
        && old.materials == new.materials;
    if !same_shape {
        return None;
    }
    let mut rate = 0.0f32;
    for (a, b) in old.lights.iter().zip(&new.lights) {
        rate = rate.max(light_change(a, b, &new.bounds)?);
    }
    let mut moves = Vec::with_capacity(old.objects.len());
    for ((a, b), bounds) in old.objects.iter().zip(&new.objects).zip(&old.bounds) {
        let (change, moved) = object_change(a, b, *bounds)?;
        rate = rate.max(change);
        moves.push(moved);
    }
    // The fixed layers only: a camera layer, fitted to its object from the camera, changes its
    // texels as the object moves nearer or further, and restarts (`Plan::new`).
    let first = old.first_layer_view as usize;
    let fixed = first..first + old.first_camera_layer as usize;
    for (a, b) in old.views[fixed.clone()].iter().zip(&new.views[fixed]) {
        rate = rate.max(layer_change(
            a,
            b,
            moves[a.object as usize],
            old.bounds[a.object as usize],
        )?);
    }
    Some(rate)
}

/// A light's change: the angle it turned by (a directional light's direction; a point light's
/// direction from each object's centre), or the relative change of its irradiance there.
fn light_change(a: &LightRaw, b: &LightRaw, bounds: &[[f32; 4]]) -> Option<f32> {
    let layout = |l: &LightRaw| (l.kind, l.first_view, l.first_layer, l.faces, l.samples);
    if layout(a) != layout(b) {
        return None;
    }
    let colour = a.colour[..3]
        .iter()
        .zip(&b.colour[..3])
        .map(|(x, y)| relative(*x, *y))
        .fold(0.0, f32::max);
    let (da, db) = (Vec3::from_slice(&a.dir[..3]), Vec3::from_slice(&b.dir[..3]));
    let turn = if a.kind == LIGHT_DIRECTIONAL {
        TURN_WEIGHT * angle(da, db)
    } else {
        bounds
            .iter()
            .map(|s| {
                let c = Vec3::from_slice(&s[..3]);
                let (ta, tb) = (da - c, db - c);
                // The irradiance falls as the square of the distance.
                let (la, lb) = (ta.length(), tb.length());
                (TURN_WEIGHT * angle(ta, tb)).max(relative(la * la, lb * lb))
            })
            .fold(0.0, f32::max)
    };
    Some(colour.max(turn))
}

/// An object's change: how far its bounding sphere's centre moves under the motion
/// `new model * old model^-1`, over its radius, plus [`TURN_WEIGHT`] times how far the sphere's
/// points move about the centre (its turn and change of scale); and that motion (world to
/// world).
fn object_change(a: &ObjectRaw, b: &ObjectRaw, bounds: [f32; 4]) -> Option<(f32, Mat4)> {
    let placed = |o: &ObjectRaw| ObjectRaw {
        model: [[0.0; 4]; 4],
        ..o.placement()
    };
    if placed(a) != placed(b) {
        return None;
    }
    let (ma, mb) = (
        Mat4::from_cols_array_2d(&a.model),
        Mat4::from_cols_array_2d(&b.model),
    );
    if ma.determinant().abs() <= f32::MIN_POSITIVE {
        return None;
    }
    let moved = mb * ma.inverse();
    let (c, radius) = (
        Vec3::from_slice(&bounds[..3]),
        bounds[3].max(f32::MIN_POSITIVE),
    );
    let shift = moved.transform_point3(c) - c;
    let turn = [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z]
        .map(|d| c + radius * d)
        .iter()
        .map(|p| (moved.transform_point3(*p) - p - shift).length() / radius)
        .fold(0.0, f32::max);
    Some((shift.length() / radius + TURN_WEIGHT * turn, moved))
}

/// A radiance layer's change: how far the surface point under each corner of its tile (at the
/// object's centre's depth) lands from where the object's motion took the old one, over the
/// object's radius; `None` where the layer's texels changed (its tile, page, texel size, kind).
fn layer_change(a: &ViewRaw, b: &ViewRaw, moved: Mat4, bounds: [f32; 4]) -> Option<f32> {
    let layout = |v: &ViewRaw| (v.tile, v.page, v.object, v.layer_kind, v.projection);
    if layout(a) != layout(b) || relative(a.texel, b.texel) > 1e-3 {
        return None;
    }
    let (pa, ia) = (
        Mat4::from_cols_array_2d(&a.view_proj),
        Mat4::from_cols_array_2d(&a.inv_view_proj),
    );
    let ib = Mat4::from_cols_array_2d(&b.inv_view_proj);
    let c = Vec3::from_slice(&bounds[..3]);
    let q = pa * c.extend(1.0);
    if q.w.abs() <= f32::MIN_POSITIVE {
        return None;
    }
    let depth = q.z / q.w;
    let radius = bounds[3].max(f32::MIN_POSITIVE);
    let at = |m: Mat4, x: f32, y: f32| {
        let p = m * glam::Vec4::new(x, y, depth, 1.0);
        p.xyz() / p.w
    };
    let change = [
        (-1.0, -1.0),
        (1.0, -1.0),
        (-1.0, 1.0),
        (1.0, 1.0),
        (0.0, 0.0),
    ]
    .iter()
    .map(|&(x, y)| {
        let expected = moved.transform_point3(at(ia, x, y));
        at(ib, x, y).distance(expected) / radius
    })
    .fold(0.0, f32::max);
    change.is_finite().then_some(change)
}

/// The angle between two directions, in radians (0 for a zero vector).
fn angle(a: Vec3, b: Vec3) -> f32 {
    let (a, b) = (a.normalize_or_zero(), b.normalize_or_zero());
    a.cross(b).length().atan2(a.dot(b))
}

/// |a - b| over the larger of the two, 0 for two zeros.
fn relative(a: f32, b: f32) -> f32 {
    let m = a.abs().max(b.abs());
    if m > 0.0 { (a - b).abs() / m } else { 0.0 }
}
