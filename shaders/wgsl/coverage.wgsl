// Coverage count: after the combination pass, counts the pixels of its coverage target by code
// (combine.wgsl: SEEN_FIXED, SEEN_CAMERA, SEEN_NONE, or SEEN_OPAQUE for opaque or background)
// into counts = (translucent pixels, camera layer only, no layer, 0).
// Each workgroup sums in shared memory first, so the global atomics see one add per group.

#include "inc/constants.wgsl"

@group(0) @binding(0) var seen: texture_2d<u32>;
@group(0) @binding(1) var<storage, read_write> counts: array<atomic<u32>, 4>;

var<workgroup> group_counts: array<atomic<u32>, 4>;

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    let size = textureDimensions(seen);
    if (all(gid.xy < size)) {
        let code = textureLoad(seen, vec2<i32>(gid.xy), 0).x;
        if (code != SEEN_OPAQUE) {
            atomicAdd(&group_counts[0], 1u);
            if (code >= SEEN_CAMERA) {
                atomicAdd(&group_counts[code - SEEN_FIXED], 1u);
            }
        }
    }
    workgroupBarrier();
    if (local < 3u) {
        let c = atomicLoad(&group_counts[local]);
        if (c > 0u) {
            atomicAdd(&counts[local], c);
        }
    }
}
