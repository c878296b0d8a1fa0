//! A compact bounding volume hierarchy over world-space triangles of every object, for the
//! reference renderer's ray casts: closest hit (camera rays), any hit (shadow rays) and every hit
//! of one object along a segment (the BSSRDF probe rays).
//!
//! Built top-down with a binned surface area heuristic (Wald 2007, "On fast construction of
//! SAH-based bounding volume hierarchies"); nodes are stored depth-first with the left child
//! directly after its parent, so a node needs only the index of its right child.

use glam::Vec3;

/// A triangle in world space with what shading needs from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    pub p: [Vec3; 3],
    /// Unit vertex normals in world space (for smooth shading).
    pub n: [Vec3; 3],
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

#[derive(Debug, Clone, Copy)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: first triangle index; interior: index of the right child (left is `self + 1`).
    index: u32,
    /// Number of triangles of a leaf; 0 for an interior node.
    count: u32,
}

/// What the ray-triangle test reads of a triangle, precomputed once (Moeller-Trumbore needs a
/// vertex and two edges): 40 bytes instead of the 76 of a [`Triangle`], so the leaves a ray
/// visits stay in cache.
#[derive(Debug, Clone, Copy)]
struct Edges {
    p0: Vec3,
    e1: Vec3,
    e2: Vec3,
    object: u32,
}

/// The hierarchy; triangles are reordered so every leaf refers to a contiguous range.
#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<Node>,
    triangles: Vec<Triangle>,
    /// `triangles[i]`'s intersection data, same order.
    edges: Vec<Edges>,
}

const BINS: usize = 12;
const MAX_LEAF: usize = 4;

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

impl Bvh {
    /// Builds the hierarchy (the triangle order is not kept; use [`Bvh::triangle`] on hits).
    pub fn new(mut triangles: Vec<Triangle>) -> Bvh {
        let mut nodes = Vec::with_capacity(2 * triangles.len() / MAX_LEAF + 1);
        if !triangles.is_empty() {
            let centroids: Vec<Vec3> = triangles.iter().map(Triangle::centroid).collect();
            let mut order: Vec<u32> = (0..triangles.len() as u32).collect();
            build_node(&mut nodes, &triangles, &centroids, &mut order, 0, 0);
            triangles = order.iter().map(|&i| triangles[i as usize]).collect();
        }
        let edges = triangles
            .iter()
            .map(|t| Edges {
                p0: t.p[0],
                e1: t.p[1] - t.p[0],
                e2: t.p[2] - t.p[0],
                object: t.object,
            })
            .collect();
        Bvh {
            nodes,
            triangles,
            edges,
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
        self.traverse(origin, dir, t_min, &mut t_far, |_, hit| {
            best = Some(hit);
            Visit::Shrink
        });
        best
    }

    /// Whether anything lies on the open segment `origin + t dir`, `t` in `(t_min, t_max)`.
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> bool {
        let mut hit = false;
        let mut t_far = t_max;
        self.traverse(origin, dir, t_min, &mut t_far, |_, _| {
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
        self.traverse(origin, dir, t_min, &mut t_far, |hit_object, hit| {
            if hit_object == object {
                f(hit);
            }
            Visit::Continue
        });
    }

    fn traverse(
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
        // IEEE division gives +-inf for zero components, which the slab test handles.
        let inv = Vec3::ONE / dir;
        let Some(root_near) = slab(&self.nodes[0], origin, inv, t_min, *t_far) else {
            return;
        };
        // Pending nodes with the distance at which the ray enters their box; the nearer child
        // is visited first, so a closest-hit query shrinks `t_far` early and skips far boxes.
        let mut stack = [(0u32, 0.0f32); 64];
        stack[0] = (0, root_near);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (index, near) = stack[top];
            if near > *t_far {
                continue;
            }
            let node = &self.nodes[index as usize];
            if node.count > 0 {
                let first = node.index as usize;
                for i in first..first + node.count as usize {
                    let tri = &self.edges[i];
                    if let Some((t, u, v)) = intersect(tri, origin, dir)
                        && t > t_min
                        && t < *t_far
                    {
                        let hit = Hit {
                            t,
                            triangle: i as u32,
                            u,
                            v,
                        };
                        match on_hit(tri.object, hit) {
                            Visit::Continue => {}
                            Visit::Shrink => *t_far = t,
                            Visit::Stop => return,
                        }
                    }
                }
            } else {
                let (left, right) = (index + 1, node.index);
                let hit_left = slab(&self.nodes[left as usize], origin, inv, t_min, *t_far);
                let hit_right = slab(&self.nodes[right as usize], origin, inv, t_min, *t_far);
                // Depth is bounded by the split recursion (at most 60 levels, see `build_node`),
                // and each level leaves at most one pending node.
                match (hit_left, hit_right) {
                    (Some(l), Some(r)) => {
                        let (first, second) = if l <= r {
                            ((left, l), (right, r))
                        } else {
                            ((right, r), (left, l))
                        };
                        stack[top] = second;
                        stack[top + 1] = first;
                        top += 2;
                    }
                    (Some(l), None) => {
                        stack[top] = (left, l);
                        top += 1;
                    }
                    (None, Some(r)) => {
                        stack[top] = (right, r);
                        top += 1;
                    }
                    (None, None) => {}
                }
            }
        }
    }
}

enum Visit {
    Continue,
    Shrink,
    Stop,
}

/// The distance at which the ray enters the node's box within `[t_min, t_max]`, if it does.
fn slab(node: &Node, origin: Vec3, inv: Vec3, t_min: f32, t_max: f32) -> Option<f32> {
    let t0 = (node.lo - origin) * inv;
    let t1 = (node.hi - origin) * inv;
    // min/max of glam ignore NaN the way we need: 0 * inf = NaN only for a zero-extent slab
    // exactly at the origin, and then the other component is kept.
    let near = t0.min(t1).max_element().max(t_min);
    let far = t0.max(t1).min_element().min(t_max);
    (near <= far).then_some(near)
}

/// Moller-Trumbore ray/triangle intersection (double-sided): (t, u, v).
fn intersect(tri: &Edges, origin: Vec3, dir: Vec3) -> Option<(f32, f32, f32)> {
    let (e1, e2) = (tri.e1, tri.e2);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-20 {
        return None;
    }
    let inv_det = 1.0 / det;
    let s = origin - tri.p0;
    let u = s.dot(p) * inv_det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv_det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some((e2.dot(q) * inv_det, u, v))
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
    // The traversal stack holds at most one pending node per level, plus one.
    if order.len() <= MAX_LEAF || depth >= 60 {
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
            object: 0,
        };
        let stack = Bvh::new(vec![same; 100]);
        let h = stack.closest(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, 0.0, 10.0);
        assert!((h.expect("the stack is hit").t - 1.0).abs() < 1e-6);
    }
}
