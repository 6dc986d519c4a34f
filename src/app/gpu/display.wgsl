// The display stages per pixel, in f32: what `core::render::display` does in f64 (tone map,
// XYZ→RGB matrix, gamut strategy, transfer, 8-bit code, non-finite colour), and the
// out-of-gamut zebra. The constants above this text are written by `gpu::shader_source` from
// their one definition in the core (TONE_CAP, the ACES and CSS constants, the strategy and
// transfer numbers, the flags).
//
// Input: XYZ tiles as Rgba32Float, read texel by texel with textureLoad (no filtering, no
// optional feature). The tone map is written as X/(1/k + |Y|) so that no product k·Y can
// overflow f32 (see `gpu::uniforms` for the range of k it takes).

struct Settings {
    rgb_from_xyz: array<vec4<f32>, 3>,
    lms_from_rgb: array<vec4<f32>, 3>,
    rgb_from_lms: array<vec4<f32>, 3>,
    lms_prime_from_oklab: array<vec4<f32>, 3>,
    oklab_from_lms_prime: array<vec4<f32>, 3>,
    // Colour of a non-finite pixel, codes/255.
    invalid: vec4<f32>,
    // The zebra's stripe colour, premultiplied.
    zebra: vec4<f32>,
    // ACES scale per channel (cyan, magenta, yellow); w: 1/k with the exposure folded in.
    aces_scale_k_inverse: vec4<f32>,
    // gamut, transfer, flags, and a word unused.
    modes: vec4<u32>,
}

// Where one tile lies: the quad in clip space, framebuffer pixel → texel, the tile's texels and
// where its first texel lies in the level, and the level (for the zebra's image coordinates).
struct Placement {
    clip: vec4<f32>,
    to_texel: vec4<f32>,
    tile: vec4<u32>,
    level: vec4<u32>,
}

@group(0) @binding(0) var<uniform> settings: Settings;
@group(1) @binding(0) var<uniform> placement: Placement;
@group(1) @binding(1) var xyz_tile: texture_2d<f32>;

// What the vertex stage hands the fragment stage: the position, and the settings' modes
// (gamut, transfer, flags). The fragment stage branches on the modes, so it takes them as a
// flat input, not from the uniform: lavapipe (Mesa 22.3) compiles a new copy of a fragment
// shader whose branches test uniform values on every draw, with the values inlined, and never
// frees it (about 0.5 MB a frame for this shader).
struct Fragment {
    @builtin(position) position: vec4<f32>,
    @location(0) @interpolate(flat) modes: vec3<u32>,
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> Fragment {
    // Two triangles over the tile's rectangle.
    let corners = array<vec2<f32>, 6>(
        vec2(0.0, 0.0), vec2(1.0, 0.0), vec2(0.0, 1.0),
        vec2(0.0, 1.0), vec2(1.0, 0.0), vec2(1.0, 1.0),
    );
    let c = corners[index];
    let p = mix(placement.clip.xy, placement.clip.zw, c);
    return Fragment(vec4(p, 0.0, 1.0), settings.modes.xyz);
}

@fragment
fn fs_main(fragment: Fragment) -> @location(0) vec4<f32> {
    let position = fragment.position;
    let size = vec2<i32>(placement.tile.xy);
    let t = vec2<i32>(floor((position.xy - placement.to_texel.xy) * placement.to_texel.zw));
    let texel = clamp(t, vec2(0), size - 1);
    let xyz = textureLoad(xyz_tile, texel, 0).xyz;
    let pixel = (vec2<u32>(texel) + placement.tile.zw) << vec2(placement.level.x);
    return shade(xyz, pixel, fragment.modes);
}

fn row_mul(m: array<vec4<f32>, 3>, v: vec3<f32>) -> vec3<f32> {
    return vec3(dot(m[0].xyz, v), dot(m[1].xyz, v), dot(m[2].xyz, v));
}

// Not a number and not infinite, from the bits: WGSL has no isNan, and a compiler may assume
// finite arithmetic.
fn finite(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7f800000u) != 0x7f800000u;
}

fn outside(rgb: vec3<f32>) -> bool {
    return any(rgb < vec3(0.0)) || any(rgb > vec3(1.0));
}

// One pixel through the stages; the result is what the framebuffer holds: codes/255, or in
// LINEAR_OUTPUT mode the mapped linear colour (for the tests' ΔEOK).
fn shade(xyz: vec3<f32>, pixel: vec2<u32>, modes: vec3<u32>) -> vec4<f32> {
    let flags = modes.z;
    let stripe = (flags & FLAG_ZEBRA) != 0u && ((pixel.x + pixel.y) / STRIPE) % 2u == 0u;
    if !(finite(xyz.x) && finite(xyz.y) && finite(xyz.z)) {
        if (flags & FLAG_LINEAR_OUTPUT) != 0u {
            return vec4(-1.0);
        }
        return with_zebra(settings.invalid.rgb, stripe);
    }
    let toned = tone_map(xyz);
    let rgb = row_mul(settings.rgb_from_xyz, toned);
    let mapped = gamut_map(rgb, toned.y, modes.x);
    if (flags & FLAG_LINEAR_OUTPUT) != 0u {
        return vec4(mapped, 1.0);
    }
    let codes = floor(clamp(encode(mapped, modes.y), vec3(0.0), vec3(1.0)) * 255.0 + 0.5);
    return with_zebra(codes / 255.0, stripe && outside(rgb));
}

// The zebra's premultiplied colour over `colour`, as egui blends its overlay.
fn with_zebra(colour: vec3<f32>, on: bool) -> vec4<f32> {
    if on {
        return vec4(settings.zebra.rgb + (1.0 - settings.zebra.a) * colour, 1.0);
    }
    return vec4(colour, 1.0);
}

// X₀ = kX/(1 + k|Y|) = X/(1/k + |Y|), likewise Y and Z (`tonemap::tone_map`), capped. A GPU
// may flush subnormal f32 to 0 in arithmetic (WGSL allows it), which at a large k would turn a
// visible near-black pixel black, so such a pixel is scaled by 2⁶⁴ from its bits first, and
// 1/k with it.
fn tone_map(xyz: vec3<f32>) -> vec3<f32> {
    var v = xyz;
    var k_inverse = settings.aces_scale_k_inverse.w;
    if subnormal(xyz.x) || subnormal(xyz.y) || subnormal(xyz.z) {
        v = vec3(scaled_up(xyz.x), scaled_up(xyz.y), scaled_up(xyz.z));
        k_inverse = ldexp(k_inverse, 64);
    }
    let d = k_inverse + abs(v.y);
    return clamp(v / d, vec3(-TONE_CAP), vec3(TONE_CAP));
}

fn subnormal(v: f32) -> bool {
    let bits = bitcast<u32>(v);
    return (bits & 0x7f800000u) == 0u && (bits & 0x007fffffu) != 0u;
}

// v·2⁶⁴, from the bits where v is subnormal (its mantissa times 2⁻¹⁴⁹⁺⁶⁴).
fn scaled_up(v: f32) -> f32 {
    let bits = bitcast<u32>(v);
    if (bits & 0x7f800000u) != 0u {
        return ldexp(v, 64);
    }
    let m = ldexp(f32(bits & 0x007fffffu), -85);
    return select(m, -m, (bits & 0x80000000u) != 0u);
}

// `GamutMapper::map`: negative luminance is black, then the strategy, then the final clip.
fn gamut_map(rgb: vec3<f32>, y: f32, gamut: u32) -> vec3<f32> {
    let largest = max(max(abs(rgb.x), abs(rgb.y)), abs(rgb.z));
    if y < -LUMINANCE_ROUNDING * largest {
        return vec3(0.0);
    }
    var out = rgb;
    switch gamut {
        case GAMUT_DESATURATE: { out = desaturate(rgb, y, largest); }
        case GAMUT_OKLCH: { out = oklch(rgb); }
        case GAMUT_COMPRESS: { out = compress(rgb); }
        default: {}
    }
    if !(finite(out.x) && finite(out.y) && finite(out.z)) {
        out = rgb;
    }
    return clamp(out, vec3(0.0), vec3(1.0));
}

// `gamut::desaturate` with the luminance y = Y₀ of the tone-mapped pixel.
fn desaturate(rgb: vec3<f32>, y: f32, largest: f32) -> vec3<f32> {
    if !outside(rgb) {
        return rgb;
    }
    if y <= LUMINANCE_ROUNDING * largest {
        return vec3(0.0);
    }
    if y >= 1.0 {
        return vec3(1.0);
    }
    var s = 1.0;
    for (var ch = 0; ch < 3; ch++) {
        let c = rgb[ch];
        if c < 0.0 {
            s = min(s, y / (y - c));
        } else if c > 1.0 {
            s = min(s, (1.0 - y) / (c - y));
        }
    }
    return y + s * (rgb - y);
}

// `gamut::aces_compress_distance` with the channel's scale precomputed.
fn aces_distance(d: f32, thr: f32, scale: f32) -> f32 {
    if d < thr {
        return d;
    }
    let n = (d - thr) / scale;
    return thr + scale * n / pow(1.0 + pow(n, ACES_POWER), 1.0 / ACES_POWER);
}

// `gamut::compress_aces`.
fn compress(rgb: vec3<f32>) -> vec3<f32> {
    let a = max(max(rgb.x, rgb.y), rgb.z);
    if a <= 0.0 {
        return vec3(0.0);
    }
    var out = rgb;
    var thresholds = ACES_THRESHOLDS;
    for (var ch = 0; ch < 3; ch++) {
        let d = (a - rgb[ch]) / a;
        if d >= thresholds[ch] {
            out[ch] = a - a * aces_distance(d, thresholds[ch], settings.aces_scale_k_inverse[ch]);
        }
    }
    if a > 1.0 {
        out = out / a;
    }
    return clamp(out, vec3(0.0), vec3(1.0));
}

fn cbrt(v: vec3<f32>) -> vec3<f32> {
    return sign(v) * pow(abs(v), vec3(1.0 / 3.0));
}

fn oklab_from_rgb(rgb: vec3<f32>) -> vec3<f32> {
    return row_mul(settings.oklab_from_lms_prime, cbrt(row_mul(settings.lms_from_rgb, rgb)));
}

fn rgb_from_oklab(lab: vec3<f32>) -> vec3<f32> {
    let lms = row_mul(settings.lms_prime_from_oklab, lab);
    return row_mul(settings.rgb_from_lms, lms * lms * lms);
}

// `gamut::oklch_css` step by step (CSS Color 4 §13.2, with its three documented deviations):
// reduce chroma at constant L and h by bisection from [0, C] down to ε until the clip is within
// the JND. The same bisection as the reference, so the two stop at the same chroma but where
// f32 rounding turns a comparison.
fn oklch(rgb: vec3<f32>) -> vec3<f32> {
    if !outside(rgb) {
        return rgb;
    }
    let origin = oklab_from_rgb(rgb);
    if origin.x >= 1.0 {
        return vec3(1.0);
    }
    if origin.x <= 0.0 {
        return vec3(0.0);
    }
    let clipped = clamp(rgb, vec3(0.0), vec3(1.0));
    if distance(oklab_from_rgb(clipped), origin) < OKLCH_JND {
        return clipped;
    }
    let c = length(origin.yz);
    var dir = vec2(1.0, 0.0);
    if c > 0.0 {
        dir = origin.yz / c;
    }
    var best = clamp(rgb_from_oklab(vec3(origin.x, 0.0, 0.0)), vec3(0.0), vec3(1.0));
    var lo = 0.0;
    var hi = c;
    var lo_in_gamut = true;
    for (var n = 0; n < 64 && hi - lo > OKLCH_EPSILON; n++) {
        let chroma = 0.5 * (lo + hi);
        let current = vec3(origin.x, chroma * dir);
        let current_rgb = rgb_from_oklab(current);
        if lo_in_gamut && !outside(current_rgb) {
            lo = chroma;
            best = current_rgb;
            continue;
        }
        let current_clipped = clamp(current_rgb, vec3(0.0), vec3(1.0));
        let e = distance(oklab_from_rgb(current_clipped), current);
        if e < OKLCH_JND {
            best = current_clipped;
            if OKLCH_JND - e < OKLCH_EPSILON {
                return best;
            }
            lo_in_gamut = false;
            lo = chroma;
        } else {
            hi = chroma;
        }
    }
    return best;
}

// The sRGB curve (`transfer::srgb_encode`) or none.
fn encode(v: vec3<f32>, transfer: u32) -> vec3<f32> {
    if transfer != TRANSFER_SRGB {
        return v;
    }
    let power = (1.0 + SRGB_OFFSET) * pow(max(v, vec3(0.0)), vec3(1.0 / SRGB_GAMMA)) - SRGB_OFFSET;
    return select(power, SRGB_SLOPE * v, v <= vec3(SRGB_LINEAR_END));
}
