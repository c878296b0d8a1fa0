// Radiance-map geometry pass (METHOD.md section 5, step 2): one translucent object seen
// orthographically from one of its K directions, or in perspective from the camera (its camera
// layer), storing per texel the linear layer depth and the normal of the visible surface point
// (the position follows from the texel and the depth, layer_point in inc/frame.wgsl).

#include "inc/mesh.wgsl"

@fragment
fn fs_main(in: VertexOut) -> @location(0) u32 {
    return pack_geometry(layer_depth(view, in.world), normalize(in.normal));
}
