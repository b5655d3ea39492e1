// Scene shader: world-space triangles with per-vertex linear colour.
//
// `encode_srgb` is 1 when the target format is not an *Srgb format (e.g. some browser
// canvases): the fragment shader then applies the sRGB transfer function itself.

struct Globals {
    view_proj: mat4x4<f32>,
    encode_srgb: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
};

@group(0) @binding(0) var<uniform> globals: Globals;

struct VsIn {
    @location(0) pos: vec2<f32>,
    @location(1) colour: vec4<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
};

@vertex
fn vs_main(v: VsIn) -> VsOut {
    var out: VsOut;
    out.clip = globals.view_proj * vec4<f32>(v.pos, 0.0, 1.0);
    out.colour = v.colour;
    return out;
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    if globals.encode_srgb == 1u {
        return vec4<f32>(linear_to_srgb(in.colour.rgb), in.colour.a);
    }
    return in.colour;
}
