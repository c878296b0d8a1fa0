// Fresnel reflectance of a dielectric boundary: the WGSL twin of lucent_engine::bssrdf::fresnel
// (same names, same order). The Fresnel-moment fits (C1, C2, C_phi, C_E) are not here: they are
// evaluated once per material on the CPU (in f64, they cancel badly in f32) and read from
// MaterialRaw.

// Exact unpolarised reflectance for light arriving from the outside (index 1) at a boundary of
// relative index eta (inside / outside); cos_theta measured outside, clamped to [0, 1].
fn fresnel_r(cos_theta: f32, eta: f32) -> f32 {
    let c = clamp(cos_theta, 0.0, 1.0);
    let sin2_t = (1.0 - c * c) / (eta * eta);
    if (sin2_t >= 1.0) {
        return 1.0;
    }
    let cos_t = sqrt(1.0 - sin2_t);
    let rs = (c - eta * cos_t) / (c + eta * cos_t);
    let rp = (eta * c - cos_t) / (eta * c + cos_t);
    return 0.5 * (rs * rs + rp * rp);
}

fn fresnel_t(cos_theta: f32, eta: f32) -> f32 {
    return 1.0 - fresnel_r(cos_theta, eta);
}
