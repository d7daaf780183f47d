// Virtual camera shader: pinhole projection with Brown-Conrady distortion applied per vertex
// (the same lines as `Intrinsics::distort`/`project` in intrinsics.rs), Lambertian shading by
// one point light, and three surfaces: plain, speckle texture, anti-aliased checkerboard.

struct Globals {
    focal: vec4<f32>,    // fx, fy, cx, cy [px]
    radial: vec4<f32>,   // k1, k2, k3, p1
    tangential: vec4<f32>, // p2, near [m], far [m], unused
    window: vec4<f32>,   // x, y, width, height of the render target in full-image pixels
    light: vec4<f32>,    // light position in camera coordinates [m], squared reference distance
    shading: vec4<f32>,  // ambient fraction, 1 / speckle tile size [1/m], unused, unused
};

struct Object {
    model_view: mat4x4<f32>, // camera from box
    material: vec4<f32>,     // plain: albedo | speckle: dark, bright | checker: square [m], squares
    offset: vec4<f32>,       // speckle offset [m] (x, y)
};

@group(0) @binding(0) var<uniform> g: Globals;
@group(0) @binding(1) var speckle_tex: texture_2d<f32>;
@group(0) @binding(2) var speckle_smp: sampler;
@group(1) @binding(0) var<uniform> obj: Object;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) patterned: f32,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) shade: f32,
    @location(2) patterned: f32,
};

@vertex
fn vs_main(v: VsIn) -> VsOut {
    let pc = (obj.model_view * vec4<f32>(v.position, 1.0)).xyz;
    let z = pc.z;
    let x = pc.x / z;
    let y = pc.y / z;
    let r2 = x * x + y * y;
    let k1 = g.radial.x;
    let k2 = g.radial.y;
    let k3 = g.radial.z;
    let p1 = g.radial.w;
    let p2 = g.tangential.x;
    let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    let xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    let yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    let u = g.focal.x * xd + g.focal.z;
    let w = g.focal.y * yd + g.focal.w;
    // The centre of pixel i is at i + 0.5 in framebuffer coordinates.
    let ndc_x = 2.0 * (u + 0.5 - g.window.x) / g.window.z - 1.0;
    let ndc_y = 1.0 - 2.0 * (w + 0.5 - g.window.y) / g.window.w;
    let near = g.tangential.y;
    let far = g.tangential.z;
    let depth = far * (z - near) / (z * (far - near));
    var out: VsOut;
    // Multiplying by z keeps the interpolation of the attributes perspective-correct.
    out.clip = vec4<f32>(ndc_x * z, ndc_y * z, depth * z, z);
    out.shade = shade(pc, (obj.model_view * vec4<f32>(v.normal, 0.0)).xyz);
    out.uv = v.uv;
    out.patterned = v.patterned;
    return out;
}

// Lambertian reflection of the point light with inverse-square falloff, normalised to 1 at the
// reference distance, plus an ambient fraction. Evaluated per vertex (Gouraud): over a 10 mm
// cell at 375 mm the irradiance varies smoothly enough that linear interpolation is within
// 0.1 % of it, and that small pattern moves with the surface, so it cannot bias a tracker; it
// saves the fragment stage two vector varyings and a normalisation.
fn shade(pc: vec3<f32>, normal: vec3<f32>) -> f32 {
    let to_light = g.light.xyz - pc;
    let d2 = dot(to_light, to_light);
    let diffuse = max(dot(normalize(normal), to_light * inverseSqrt(d2)), 0.0) * g.light.w / d2;
    let ambient = g.shading.x;
    return ambient + (1.0 - ambient) * diffuse;
}

fn lit(albedo: f32, i: VsOut) -> vec4<f32> {
    let value = clamp(albedo * i.shade, 0.0, 1.0);
    return vec4<f32>(value, value, value, 1.0);
}

@fragment
fn fs_plain(i: VsOut) -> @location(0) vec4<f32> {
    return lit(obj.material.x, i);
}

@fragment
fn fs_speckle(i: VsOut) -> @location(0) vec4<f32> {
    // Level 0, bilinear: the speckle is band-limited below the camera's Nyquist frequency
    // already (speckle.rs), so no mip-mapping is needed at the working distance.
    let t = textureSampleLevel(speckle_tex, speckle_smp, (i.uv + obj.offset.xy) * g.shading.y, 0.0).r;
    let dark = obj.material.x;
    let bright = obj.material.y;
    let albedo = mix(0.5 * (dark + bright), mix(dark, bright, t), i.patterned);
    return lit(albedo, i);
}

// Step from 0 to 1 filtered by a tent of half-width 1 px (the pixel's box convolved with a
// one-pixel box point-spread function of the lens), at signed distance d [px] from the edge.
fn tent_step(d: vec2<f32>) -> vec2<f32> {
    let c = clamp(d, vec2<f32>(-1.0), vec2<f32>(1.0));
    let a = 1.0 - abs(c);
    return select(0.5 * (1.0 + c) * (1.0 + c), 1.0 - 0.5 * a * a, c > vec2<f32>(0.0));
}

@fragment
fn fs_checker(i: VsOut) -> @location(0) vec4<f32> {
    let square = obj.material.x;
    let n = obj.material.y;
    let q = i.uv / square + 0.5 * n;          // in squares, 0..n over the pattern
    // Pixel footprint in q along each axis.
    let wq = max(sqrt(dpdx(q) * dpdx(q) + dpdy(q) * dpdy(q)), vec2<f32>(1e-6));
    // Inside the pattern's boundary cells the colour is that cell's (its outer edge is the
    // pattern border, filtered below), so clamp to the boundary cells' centres.
    let qc = clamp(q, vec2<f32>(0.5), vec2<f32>(n - 0.5));
    // Per axis: +1 / -1 parity of the cell right of the nearest line, smoothed across it.
    let m = round(qc);
    let parity = 1.0 - 2.0 * (m - 2.0 * floor(0.5 * m));
    let s = parity * (2.0 * tent_step((qc - m) / wq) - 1.0);
    let checker = 0.5 + 0.5 * s.x * s.y;
    let inside2 = tent_step(min(q, n - q) / wq);
    let inside = inside2.x * inside2.y;
    let albedo = mix(0.9, mix(0.9, mix(0.05, 0.9, checker), inside), i.patterned);
    return lit(albedo, i);
}
