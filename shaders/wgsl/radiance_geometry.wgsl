// Radiance-map geometry pass (METHOD.md section 5, step 2): one translucent object seen
// orthographically from one of its K directions, storing per texel the depth and normal of the
// visible surface point (the position follows from the texel and the depth).

#include "inc/mesh.wgsl"

@fragment
fn fs_main(in: VertexOut) -> @location(0) u32 {
    // Orthographic projection: the fragment depth is the linear depth in the layer.
    return pack_geometry(in.clip.z, normalize(in.normal));
}
