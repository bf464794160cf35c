// pawlink viewer: lit meshes (per-instance transform and colour) and flat overlays.

struct Globals {
    view_proj: mat4x4<f32>,
    // Direction towards the light, world frame.
    light: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

struct LitIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    @location(6) colour: vec4<f32>,
};

struct LitOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) colour: vec4<f32>,
};

@vertex
fn vs_lit(v: LitIn) -> LitOut {
    let model = mat4x4<f32>(v.m0, v.m1, v.m2, v.m3);
    var out: LitOut;
    out.clip = globals.view_proj * model * vec4<f32>(v.pos, 1.0);
    out.normal = (model * vec4<f32>(v.normal, 0.0)).xyz;
    out.colour = v.colour;
    return out;
}

@fragment
fn fs_lit(i: LitOut) -> @location(0) vec4<f32> {
    let n = normalize(i.normal);
    // Two-sided diffuse light plus a sky term: mesh files do not all wind their triangles alike.
    let diffuse = abs(dot(n, globals.light.xyz));
    let sky = 0.5 + 0.5 * n.z;
    let k = 0.4 + 0.45 * diffuse + 0.15 * sky;
    return vec4<f32>(i.colour.rgb * k, i.colour.a);
}

struct FlatIn {
    @location(0) pos: vec3<f32>,
    @location(1) colour: vec4<f32>,
};

struct FlatOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
};

@vertex
fn vs_flat(v: FlatIn) -> FlatOut {
    var out: FlatOut;
    out.clip = globals.view_proj * vec4<f32>(v.pos, 1.0);
    out.colour = v.colour;
    return out;
}

@fragment
fn fs_flat(i: FlatOut) -> @location(0) vec4<f32> {
    return i.colour;
}
