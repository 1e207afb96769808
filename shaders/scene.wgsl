// The rig scene: instanced primitive meshes with directional + ambient light and a small
// specular highlight. World space is the simulator base frame (x forward, y right, z down).

struct Globals {
    clip_from_world: mat4x4<f32>,
    // Direction toward the light (world), w unused.
    light_dir: vec4<f32>,
    // Eye position (world), w unused.
    eye: vec4<f32>,
    // Ambient light colour, w unused.
    ambient: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) model_0: vec4<f32>,
    @location(3) model_1: vec4<f32>,
    @location(4) model_2: vec4<f32>,
    @location(5) model_3: vec4<f32>,
    @location(6) normal_0: vec4<f32>,
    @location(7) normal_1: vec4<f32>,
    @location(8) normal_2: vec4<f32>,
    @location(9) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    let model = mat4x4<f32>(v.model_0, v.model_1, v.model_2, v.model_3);
    let normal_matrix = mat3x3<f32>(v.normal_0.xyz, v.normal_1.xyz, v.normal_2.xyz);
    let world = model * vec4<f32>(v.position, 1.0);
    var out: VertexOut;
    out.clip = globals.clip_from_world * world;
    out.world_pos = world.xyz;
    out.normal = normal_matrix * v.normal;
    out.color = v.color;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    let to_eye = normalize(globals.eye.xyz - in.world_pos);
    // Double-sided: light the face that looks at the camera.
    if (dot(n, to_eye) < 0.0) {
        n = -n;
    }
    let l = normalize(globals.light_dir.xyz);
    let diffuse = max(dot(n, l), 0.0);
    let rgb = in.color.rgb * (globals.ambient.rgb + vec3<f32>(0.75) * diffuse);
    return vec4<f32>(rgb, 1.0);
}

// The ground grid: unlit lines, colour carried in the vertex "normal" slot.
struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec3<f32>,
};

@vertex
fn vs_line(@location(0) position: vec3<f32>, @location(1) color: vec3<f32>) -> LineOut {
    var out: LineOut;
    out.clip = globals.clip_from_world * vec4<f32>(position, 1.0);
    out.color = color;
    return out;
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.color, 1.0);
}
