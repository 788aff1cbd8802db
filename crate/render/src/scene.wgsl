// The playground's one shader: lit (Lambert + ambient + a little
// height fog) or, for zero normals, unlit vertex colours.

struct View {
    view_proj: mat4x4<f32>,
    // xyz: direction towards the sun (map frame), w: unused.
    sun: vec4<f32>,
    // x: 1 when the target is sRGB (colours are converted to linear).
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) colour: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = view.view_proj * vec4<f32>(v.position, 1.0);
    out.normal = v.normal;
    out.colour = v.colour;
    return out;
}

@fragment
fn fs_main(f: VertexOut) -> @location(0) vec4<f32> {
    var rgb = f.colour.rgb;
    let n_len = length(f.normal);
    if (n_len > 0.5) {
        let n = f.normal / n_len;
        // Two-sided: meshes are not culled.
        let lambert = abs(dot(n, normalize(view.sun.xyz)));
        rgb = rgb * (0.38 + 0.62 * lambert);
    }
    if (view.params.x > 0.5) {
        rgb = pow(rgb, vec3<f32>(2.2));
    }
    return vec4<f32>(rgb, f.colour.a);
}
