//! A compact bounding volume hierarchy over world-space triangles of every object, for the
//! reference renderer's ray casts: closest hit (camera rays), any hit (shadow rays) and every hit
//! of one object along a segment (the BSSRDF probe rays).
//!
//! Built top-down as a binary tree with a binned surface area heuristic (Wald 2007, "On fast
//! construction of SAH-based bounding volume hierarchies"), then collapsed into a 4-wide tree
//! whose nodes hold their children's boxes and whose leaves hold triangles in groups of four,
//! both laid out one coordinate per SIMD vector, so that a ray tests four boxes or four
//! triangles at once (Wald et al. 2008, "Getting rid of packets"; Dammertz et al. 2008,
//! "Shallow bounding volume hierarchies for fast SIMD ray tracing of incoherent rays").
//! Shadow rays stop at the first hit found; closest-hit rays visit children nearest first.

use glam::{Vec3, Vec4};

/// A triangle in world space with what shading needs from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    pub p: [Vec3; 3],
    /// Unit vertex normals in world space (for smooth shading).
    pub n: [Vec3; 3],
    /// Texture coordinates of the vertices (0 for a mesh without them).
    pub uv: [[f32; 2]; 3],
    /// Index of the object in `FrameData::objects`.
    pub object: u32,
}

impl Triangle {
    /// Unnormalised geometric normal (counter-clockwise winding, outward for closed meshes).
    pub fn geometric_normal(&self) -> Vec3 {
        (self.p[1] - self.p[0]).cross(self.p[2] - self.p[0])
    }

    fn centroid(&self) -> Vec3 {
        (self.p[0] + self.p[1] + self.p[2]) / 3.0
    }
}

/// Where a ray hit a triangle: distance along the (unit) direction and barycentrics of p1, p2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub triangle: u32,
    pub u: f32,
    pub v: f32,
}

/// A node of the binary hierarchy the builder makes; [`Bvh::new`] collapses it into [`Node4`]s.
#[derive(Debug, Clone, Copy)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: first triangle index; interior: index of the right child (left is `self + 1`).
    index: u32,
    /// Number of triangles of a leaf; 0 for an interior node.
    count: u32,
}

/// A node of the 4-wide hierarchy the rays traverse: the boxes of up to four children, one
/// coordinate of all four per vector, so that one SIMD slab test (Wald et al. 2008, "Getting
/// rid of packets") tests them all.
#[derive(Debug, Clone, Copy)]
struct Node4 {
    /// `bounds[0]` is the low corner, `bounds[1]` the high one, each as x, y, z of the 4 slots.
    /// A ray enters a slab through the low plane where its direction is positive and through the
    /// high one where it is negative ([`Ray4::far_plane`]), so an unused slot, with lo = +inf
    /// and hi = -inf, is entered at +inf and left at -inf: every ray misses it.
    bounds: [[Vec4; 3]; 2],
    /// Interior child: its index in `nodes`; leaf: its first packet.
    child: [u32; 4],
    /// Leaf: number of packets (at least 1); interior child or unused slot: 0.
    packets: [u32; 4],
}

/// Four triangles for the SIMD ray-triangle test (Moeller-Trumbore needs a vertex and two
/// edges), one coordinate of all four per vector. A leaf's last packet is padded with
/// zero-area lanes, which no ray hits.
#[derive(Debug, Clone, Copy)]
struct Packet {
    p0: [Vec4; 3],
    e1: [Vec4; 3],
    e2: [Vec4; 3],
    /// Index in `triangles` of each lane (`u32::MAX` for padding).
    triangle: [u32; 4],
    object: [u32; 4],
}

/// The hierarchy; triangles are reordered so every leaf refers to a contiguous range.
#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<Node4>,
    triangles: Vec<Triangle>,
    packets: Vec<Packet>,
}

const BINS: usize = 12;
const MAX_LEAF: usize = 4;

/// Pending entries of the traversal stack: at most 3 per level of the 4-wide hierarchy, whose
/// depth is at most the binary one's (`MAX_DEPTH` levels, bounded in `build_node`), plus the 4 children
/// of the node being expanded.
const STACK: usize = 3 * MAX_DEPTH as usize + 4;

/// Deepest level of the binary hierarchy: deeper nodes become leaves, however many triangles
/// they hold (2^32 triangles would need no more levels with balanced splits), so that the
/// traversal stack, filled anew for every ray, stays small.
const MAX_DEPTH: u32 = 32;

#[derive(Clone, Copy)]
struct Aabb {
    lo: Vec3,
    hi: Vec3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        lo: Vec3::splat(f32::INFINITY),
        hi: Vec3::splat(f32::NEG_INFINITY),
    };

    fn grow(&mut self, p: Vec3) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }

    fn merge(&mut self, o: &Aabb) {
        self.lo = self.lo.min(o.lo);
        self.hi = self.hi.max(o.hi);
    }

    fn area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec3::ZERO);
        2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
    }
}

/// A node or leaf waiting on the traversal stack, with the distance at which the ray enters it.
#[derive(Clone, Copy)]
struct Pending {
    child: u32,
    packets: u32,
    near: f32,
}

/// A ray as the SIMD tests read it: every coordinate splatted over the four lanes.
struct Ray4 {
    origin: [Vec4; 3],
    dir: [Vec4; 3],
    /// Reciprocal direction for the slab test, of a direction whose zero components are replaced
    /// by +-1e-20 (the sign kept), so that no 0 * inf makes a NaN; the change moves the ray by
    /// 1e-20 of the distance travelled, far below rounding.
    inv: [Vec4; 3],
    /// Per axis, the index into [`Node4::bounds`] of the plane through which the ray leaves a
    /// box: 1 (high) where the direction is positive, 0 (low) where it is negative.
    far_plane: [usize; 3],
}

impl Ray4 {
    fn new(origin: Vec3, dir: Vec3) -> Ray4 {
        let safe = |d: f32| {
            if d.abs() < 1e-20 {
                1e-20f32.copysign(d)
            } else {
                d
            }
        };
        let axis = |k: usize| {
            (
                Vec4::splat(origin[k]),
                Vec4::splat(dir[k]),
                Vec4::splat(1.0 / safe(dir[k])),
                usize::from(safe(dir[k]) > 0.0),
            )
        };
        let (x, y, z) = (axis(0), axis(1), axis(2));
        Ray4 {
            origin: [x.0, y.0, z.0],
            dir: [x.1, y.1, z.1],
            inv: [x.2, y.2, z.2],
            far_plane: [x.3, y.3, z.3],
        }
    }

    /// The bit mask of the slots of `node` whose boxes the ray crosses within `[t_min, t_max]`,
    /// and the entry distances.
    #[inline(always)]
    fn slabs(&self, node: &Node4, t_min: f32, t_max: f32) -> (u32, Vec4) {
        let mut near = Vec4::splat(t_min);
        let mut far = Vec4::splat(t_max);
        for k in 0..3 {
            let f = self.far_plane[k];
            near = near.max((node.bounds[1 - f][k] - self.origin[k]) * self.inv[k]);
            far = far.min((node.bounds[f][k] - self.origin[k]) * self.inv[k]);
        }
        (near.cmple(far).bitmask(), near)
    }

    /// Moeller-Trumbore on the four triangles of `pk` (double-sided), the operations in the
    /// order of the scalar form (`dir x e2`, `s . p`, `s x e1`, ...), so each lane gives the
    /// scalar test's distances and barycentrics: the bit mask of the lanes hit with `t` in
    /// `(t_min, t_max)`, and `t`, `u`, `v` per lane.
    #[inline(always)]
    fn triangles(&self, pk: &Packet, t_min: f32, t_max: f32) -> (u32, Vec4, Vec4, Vec4) {
        let [dx, dy, dz] = self.dir;
        let [e1x, e1y, e1z] = pk.e1;
        let [e2x, e2y, e2z] = pk.e2;
        let px = dy * e2z - e2y * dz;
        let py = dz * e2x - e2z * dx;
        let pz = dx * e2y - e2x * dy;
        let det = e1x * px + e1y * py + e1z * pz;
        let inv_det = Vec4::ONE / det;
        let sx = self.origin[0] - pk.p0[0];
        let sy = self.origin[1] - pk.p0[1];
        let sz = self.origin[2] - pk.p0[2];
        let u = (sx * px + sy * py + sz * pz) * inv_det;
        let qx = sy * e1z - e1y * sz;
        let qy = sz * e1x - e1z * sx;
        let qz = sx * e1y - e1x * sy;
        let v = (dx * qx + dy * qy + dz * qz) * inv_det;
        let t = (e2x * qx + e2y * qy + e2z * qz) * inv_det;
        // Padding lanes have det = 0 and fail the first test; NaN fails every comparison.
        let hit = det.abs().cmpge(Vec4::splat(1e-20))
            & u.cmpge(Vec4::ZERO)
            & u.cmple(Vec4::ONE)
            & v.cmpge(Vec4::ZERO)
            & (u + v).cmple(Vec4::ONE)
            & t.cmpgt(Vec4::splat(t_min))
            & t.cmplt(Vec4::splat(t_max));
        (hit.bitmask(), t, u, v)
    }
}

impl Bvh {
    /// Builds the hierarchy (the triangle order is not kept; use [`Bvh::triangle`] on hits).
    pub fn new(mut triangles: Vec<Triangle>) -> Bvh {
        let mut binary = Vec::with_capacity(2 * triangles.len() / MAX_LEAF + 1);
        let mut nodes = Vec::with_capacity(triangles.len() / MAX_LEAF + 1);
        let mut packets = Vec::with_capacity(triangles.len() / MAX_LEAF + 1);
        if !triangles.is_empty() {
            let centroids: Vec<Vec3> = triangles.iter().map(Triangle::centroid).collect();
            let mut order: Vec<u32> = (0..triangles.len() as u32).collect();
            build_node(&mut binary, &triangles, &centroids, &mut order, 0, 0);
            triangles = order.iter().map(|&i| triangles[i as usize]).collect();
            collapse(&binary, 0, &triangles, &mut nodes, &mut packets);
        }
        Bvh {
            nodes,
            triangles,
            packets,
        }
    }

    pub fn triangle(&self, index: u32) -> &Triangle {
        &self.triangles[index as usize]
    }

    pub fn triangles(&self) -> &[Triangle] {
        &self.triangles
    }

    /// The closest hit with `t` in `(t_min, t_max)`; `dir` need not be unit (t is in its units).
    pub fn closest(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut t_far = t_max;
        self.traverse::<true>(origin, dir, t_min, &mut t_far, |_, hit| {
            best = Some(hit);
            Visit::Shrink
        });
        best
    }

    /// Whether anything lies on the open segment `origin + t dir`, `t` in `(t_min, t_max)`:
    /// stops at the first hit found, whatever its distance.
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> bool {
        let mut hit = false;
        let mut t_far = t_max;
        self.traverse::<false>(origin, dir, t_min, &mut t_far, |_, _| {
            hit = true;
            Visit::Stop
        });
        hit
    }

    /// Calls `f` for every hit of triangles of `object` with `t` in `(t_min, t_max)`, in no
    /// particular order.
    pub fn for_each_hit(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        object: u32,
        mut f: impl FnMut(Hit),
    ) {
        let mut t_far = t_max;
        self.traverse::<false>(origin, dir, t_min, &mut t_far, |hit_object, hit| {
            if hit_object == object {
                f(hit);
            }
            Visit::Continue
        });
    }

    /// Visits the leaves the ray reaches within `(t_min, t_far)`, calling `on_hit` for each
    /// triangle hit; `Visit::Shrink` makes the hit's distance the new `t_far`. With `ORDERED`
    /// the children of a node are visited nearest first, so a closest-hit query shrinks `t_far`
    /// early and skips far boxes; queries that do not shrink it save the sort.
    fn traverse<const ORDERED: bool>(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_far: &mut f32,
        mut on_hit: impl FnMut(u32, Hit) -> Visit,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let ray = Ray4::new(origin, dir);
        // A constant fill compiles to one memset; the root entry is written after it.
        let mut stack = [Pending {
            child: 0,
            packets: 0,
            near: 0.0,
        }; STACK];
        stack[0].near = t_min;
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let entry = stack[top];
            if entry.near > *t_far {
                continue;
            }
            if entry.packets > 0 {
                let first = entry.child as usize;
                for pk in &self.packets[first..first + entry.packets as usize] {
                    let (mut lanes, t, u, v) = ray.triangles(pk, t_min, *t_far);
                    // Arrays, not vectors: a vector's lane picked by a run-time index compiles to
                    // a jump table.
                    let (t, u, v) = (t.to_array(), u.to_array(), v.to_array());
                    while lanes != 0 {
                        let k = lanes.trailing_zeros() as usize;
                        lanes &= lanes - 1;
                        // An earlier lane may have shrunk t_far.
                        if t[k] >= *t_far {
                            continue;
                        }
                        let hit = Hit {
                            t: t[k],
                            triangle: pk.triangle[k],
                            u: u[k],
                            v: v[k],
                        };
                        match on_hit(pk.object[k], hit) {
                            Visit::Continue => {}
                            Visit::Shrink => *t_far = t[k],
                            Visit::Stop => return,
                        }
                    }
                }
                continue;
            }
            let node = &self.nodes[entry.child as usize];
            let (mut slots, near) = ray.slabs(node, t_min, *t_far);
            let near = near.to_array();
            let base = top;
            while slots != 0 {
                let k = slots.trailing_zeros() as usize;
                slots &= slots - 1;
                let mut at = top;
                if ORDERED {
                    // Insertion by decreasing entry distance: the nearest child ends on top.
                    while at > base && stack[at - 1].near < near[k] {
                        stack[at] = stack[at - 1];
                        at -= 1;
                    }
                }
                stack[at] = Pending {
                    child: node.child[k],
                    packets: node.packets[k],
                    near: near[k],
                };
                top += 1;
            }
        }
    }
}

enum Visit {
    Continue,
    Shrink,
    Stop,
}

/// Appends to `nodes` the 4-wide node of the binary subtree at `index` (and, depth first, its
/// descendants), and to `packets` its leaves' triangles; returns the node's index. The slots
/// start as the binary node's two children; the interior slot of largest surface area is
/// replaced by its own two children until there are four (or only leaves).
fn collapse(
    binary: &[Node],
    index: usize,
    triangles: &[Triangle],
    nodes: &mut Vec<Node4>,
    packets: &mut Vec<Packet>,
) -> u32 {
    let node = &binary[index];
    let mut slots: Vec<usize> = if node.count > 0 {
        vec![index]
    } else {
        vec![index + 1, node.index as usize]
    };
    while slots.len() < 4 {
        let area = |i: usize| {
            Aabb {
                lo: binary[i].lo,
                hi: binary[i].hi,
            }
            .area()
        };
        let Some(widest) = (0..slots.len())
            .filter(|&k| binary[slots[k]].count == 0)
            .max_by(|&a, &b| area(slots[a]).total_cmp(&area(slots[b])))
        else {
            break;
        };
        let open = slots[widest];
        slots[widest] = open + 1;
        slots.push(binary[open].index as usize);
    }
    let me = nodes.len();
    nodes.push(Node4 {
        bounds: [
            [Vec4::splat(f32::INFINITY); 3],
            [Vec4::splat(f32::NEG_INFINITY); 3],
        ],
        child: [0; 4],
        packets: [0; 4],
    });
    for (k, &slot) in slots.iter().enumerate() {
        let b = &binary[slot];
        for axis in 0..3 {
            nodes[me].bounds[0][axis][k] = b.lo[axis];
            nodes[me].bounds[1][axis][k] = b.hi[axis];
        }
        if b.count > 0 {
            nodes[me].child[k] = packets.len() as u32;
            let range = b.index as usize..(b.index + b.count) as usize;
            for chunk in range.collect::<Vec<_>>().chunks(4) {
                packets.push(packet(triangles, chunk));
            }
            nodes[me].packets[k] = (packets.len() as u32) - nodes[me].child[k];
        } else {
            nodes[me].child[k] = collapse(binary, slot, triangles, nodes, packets);
        }
    }
    me as u32
}

/// The packet of up to four triangles (by index), padded with zero-area lanes.
fn packet(triangles: &[Triangle], lanes: &[usize]) -> Packet {
    let mut pk = Packet {
        p0: [Vec4::ZERO; 3],
        e1: [Vec4::ZERO; 3],
        e2: [Vec4::ZERO; 3],
        triangle: [u32::MAX; 4],
        object: [u32::MAX; 4],
    };
    for (k, &i) in lanes.iter().enumerate() {
        let t = &triangles[i];
        let (e1, e2) = (t.p[1] - t.p[0], t.p[2] - t.p[0]);
        for axis in 0..3 {
            pk.p0[axis][k] = t.p[0][axis];
            pk.e1[axis][k] = e1[axis];
            pk.e2[axis][k] = e2[axis];
        }
        pk.triangle[k] = i as u32;
        pk.object[k] = t.object;
    }
    pk
}

fn build_node(
    nodes: &mut Vec<Node>,
    tris: &[Triangle],
    centroids: &[Vec3],
    order: &mut [u32],
    first: u32,
    depth: u32,
) {
    let mut bounds = Aabb::EMPTY;
    let mut cbounds = Aabb::EMPTY;
    for &i in order.iter() {
        for p in tris[i as usize].p {
            bounds.grow(p);
        }
        cbounds.grow(centroids[i as usize]);
    }
    let me = nodes.len();
    nodes.push(Node {
        lo: bounds.lo,
        hi: bounds.hi,
        index: first,
        count: order.len() as u32,
    });
    // Bounding the depth bounds the traversal stack (`STACK`).
    if order.len() <= MAX_LEAF || depth >= MAX_DEPTH {
        return;
    }
    let extent = cbounds.hi - cbounds.lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    if extent[axis] <= 0.0 {
        // All centroids coincide: no split separates them; keep a (large) leaf.
        return;
    }
    let lo = cbounds.lo[axis];
    let scale = BINS as f32 / extent[axis];
    let bin_of = |i: u32| (((centroids[i as usize][axis] - lo) * scale) as usize).min(BINS - 1);
    let mut bin_box = [Aabb::EMPTY; BINS];
    let mut bin_count = [0usize; BINS];
    for &i in order.iter() {
        let b = bin_of(i);
        bin_count[b] += 1;
        for p in tris[i as usize].p {
            bin_box[b].grow(p);
        }
    }
    // Sweep from the right to get the cost of every right part, then from the left.
    let mut right_area = [0.0f32; BINS];
    let mut right_count = [0usize; BINS];
    let mut acc = Aabb::EMPTY;
    let mut n = 0;
    for b in (1..BINS).rev() {
        acc.merge(&bin_box[b]);
        n += bin_count[b];
        right_area[b] = acc.area();
        right_count[b] = n;
    }
    let mut best = (f32::INFINITY, 0);
    let mut acc = Aabb::EMPTY;
    let mut n = 0;
    for b in 0..BINS - 1 {
        acc.merge(&bin_box[b]);
        n += bin_count[b];
        if n == 0 || right_count[b + 1] == 0 {
            continue;
        }
        let cost = acc.area() * n as f32 + right_area[b + 1] * right_count[b + 1] as f32;
        if cost < best.0 {
            best = (cost, b);
        }
    }
    if !best.0.is_finite() {
        return;
    }
    // Splitting must beat intersecting every triangle of this node (traversal cost ~ 1 triangle).
    let leaf_cost = bounds.area() * order.len() as f32;
    if order.len() <= 16 && best.0 + bounds.area() >= leaf_cost {
        return;
    }
    let split = best.1;
    let mut mid = 0;
    for k in 0..order.len() {
        if bin_of(order[k]) <= split {
            order.swap(k, mid);
            mid += 1;
        }
    }
    let (left, right) = order.split_at_mut(mid);
    nodes[me].count = 0;
    build_node(nodes, tris, centroids, left, first, depth + 1);
    nodes[me].index = nodes.len() as u32;
    build_node(nodes, tris, centroids, right, first + mid as u32, depth + 1);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_and_degenerate_inputs_do_not_panic() {
        let empty = Bvh::new(Vec::new());
        assert!(empty.closest(Vec3::ZERO, Vec3::X, 0.0, 1.0).is_none());
        let same = Triangle {
            p: [Vec3::ZERO, Vec3::X, Vec3::Y],
            n: [Vec3::Z; 3],
            uv: [[0.0; 2]; 3],
            object: 0,
        };
        let stack = Bvh::new(vec![same; 100]);
        let h = stack.closest(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, 0.0, 10.0);
        assert!((h.expect("the stack is hit").t - 1.0).abs() < 1e-6);
    }
}
