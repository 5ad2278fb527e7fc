// shadertoy-local default demo: a small still life of signed-distance primitives on a
// checkered floor, lit by a low sun (soft shadows) and the sky (ambient occlusion), seen
// from a camera that slowly orbits with iTime (drag the mouse to steer it).
// Written for this project; original code. Primitives come from the bundled library.
#include <sdf.glsl>

// ---- settings -----------------------------------------------------------------------
#define MAX_STEPS      80     // primary ray march budget
#define HIT_PIXELS     0.35   // hit when the distance is below this fraction of a pixel footprint
#define SHADOW_STEPS   28     // soft shadow march budget
#define SHADOW_K       10.0   // shadow sharpness (larger = harder penumbrae)
#define FOCAL          2.2    // focal length in units of half the screen height
#ifndef AA                    // samples per pixel = AA * AA; 1 on low-end hardware
  #ifdef HW_PERFORMANCE
    #if HW_PERFORMANCE == 0
      #define AA 1
    #endif
  #endif
  #ifndef AA
    #define AA 2
  #endif
#endif

#define ZERO (min(iFrame, 0)) // unknown to the compiler: keeps loops rolled, map() inlined once per loop

const vec3 SUN_DIR = vec3(0.686, 0.242, -0.686);          // normalized below
const vec3 SUN_COL = vec3(1.00, 0.82, 0.60) * 2.8;
const vec3 SKY_ZENITH = vec3(0.10, 0.27, 0.62);
const vec3 SKY_HORIZON = vec3(0.58, 0.68, 0.80);

// Axis-aligned box that holds every object (the floor is traced analytically).
const vec3 BOUND_MIN = vec3(-2.15, -0.05, -1.85);
const vec3 BOUND_MAX = vec3( 2.35,  1.65,  1.55);

// ---- scene --------------------------------------------------------------------------
mat2 rot2(float a)
{
    float c = cos(a), s = sin(a);
    return mat2(c, s, -s, c);
}

float sphereHeight()                                    // the orange sphere bobs gently
{
    return 1.0 + 0.08 * sin(0.9 * iTime);
}

// The objects, one distance each; map() and material() both read them from here.
// x: pedestal, y: sphere, z: torus, w: capsule; the cut cube is returned in cube.
vec4 objects(vec3 p, out float cube)
{
    float pedestal = sdRoundBox(p - vec3(0.0, 0.32, 0.0), vec3(0.6, 0.32, 0.6), 0.1);
    float sphere = sdSphere(p - vec3(0.0, sphereHeight(), 0.0), 0.45);

    vec3 q = p - vec3(1.65, 0.58, -0.55);               // upright torus, turned about y
    q.xz = rot2(0.6) * q.xz;
    float torus = sdTorus(q.xzy, vec2(0.45, 0.13));

    float capsule = sdCapsule(p, vec3(-1.0, 0.2, 1.25), vec3(-1.85, 0.2, 0.35), 0.2);

    vec3 c = p - vec3(-1.3, 0.35, -1.25);               // cube with a sphere carved out of it
    c.xz = rot2(-0.4) * c.xz;
    cube = opSubtraction(sdSphere(c, 0.45), sdBox(c, vec3(0.35)));

    return vec4(pedestal, sphere, torus, capsule);
}

// Distance to the objects (not the floor).
float map(vec3 p)
{
    float cube;
    vec4 d = objects(p, cube);
    float d0 = opSmoothUnion(d.x, d.y, 0.0875);
    return opUnion(opUnion(d0, cube), opUnion(d.z, d.w));
}

// Albedo (linear) of the object nearest to p.
vec3 material(vec3 p)
{
    float cube;
    vec4 d = objects(p, cube);
    // pedestal and sphere blend through their smooth union
    vec3 col = mix(vec3(0.62, 0.58, 0.52), vec3(0.80, 0.26, 0.08), smoothstep(-0.12, 0.12, d.x - d.y));
    float best = opSmoothUnion(d.x, d.y, 0.0875);
    if (d.z < best) { best = d.z; col = vec3(0.05, 0.40, 0.42); }
    if (d.w < best) { best = d.w; col = vec3(0.72, 0.10, 0.13); }
    if (cube < best) { col = vec3(0.22, 0.26, 0.62); }
    return col;
}

// ---- helpers ------------------------------------------------------------------------
// Ray against an axis-aligned box (slab test): (t_near, t_far); a miss has t_near > t_far.
vec2 rayBox(vec3 ro, vec3 rd, vec3 bmin, vec3 bmax)
{
    // avoid 0 * inf = NaN for rays parallel to a slab
    vec3 safeRd = mix(rd, vec3(1e-7), lessThan(abs(rd), vec3(1e-7)));
    vec3 inv = 1.0 / safeRd;
    vec3 t0 = (bmin - ro) * inv;
    vec3 t1 = (bmax - ro) * inv;
    vec3 tLo = min(t0, t1);
    vec3 tHi = max(t0, t1);
    return vec2(max(max(tLo.x, tLo.y), tLo.z), min(min(tHi.x, tHi.y), tHi.z));
}

bool insideBound(vec3 p, float margin)
{
    return all(greaterThan(p, BOUND_MIN - margin)) && all(lessThan(p, BOUND_MAX + margin));
}

// Gradient from four samples at the corners of a tetrahedron, step h.
vec3 calcNormal(vec3 p, float h)
{
    const vec3 corners[4] = vec3[4](vec3( 1.0, -1.0, -1.0), vec3(-1.0, -1.0,  1.0),
                                    vec3(-1.0,  1.0, -1.0), vec3( 1.0,  1.0,  1.0));
    vec3 g = vec3(0.0);
    for (int i = ZERO; i < 4; i++)
        g += corners[i] * map(p + corners[i] * h);
    return g / max(length(g), 1e-12);
}

// Soft shadow toward the sun over [tmin, tmax]. Each step estimates how close the ray passed
// to the surface between the last two samples (where their unbounding spheres meet), which
// removes most banding at a small step count.
float softShadow(vec3 ro, vec3 rd, float tmin, float tmax)
{
    float res = 1.0;
    float t = tmin;
    float prevH = 1e10;
    float stepLen = 0.0;
    for (int i = ZERO; i < SHADOW_STEPS; i++)
    {
        float h = map(ro + rd * t);
        // spheres of radius prevH (at t - stepLen) and h (at t): where do they intersect?
        float y = (stepLen * stepLen + h * h - prevH * prevH) / (2.0 * max(stepLen, 1e-6));
        bool meet = abs(y) < h;
        float d = meet ? sqrt(h * h - y * y) : h;
        y = meet ? y : 0.0;
        res = min(res, SHADOW_K * d / max(t - y, 1e-4));
        prevH = h;
        stepLen = clamp(h, 0.015, 0.25);
        t += stepLen;
        if (res < 0.004 || t > tmax) break;
    }
    res = clamp(res, 0.0, 1.0);
    return res * res * (3.0 - 2.0 * res);
}

// Ambient occlusion from five samples along the normal, floor included.
float ambientOcclusion(vec3 p, vec3 n)
{
    float occ = 0.0;
    float weight = 1.0;
    for (int i = ZERO; i < 5; i++)
    {
        float h = 0.02 + 0.11 * float(i);
        vec3 s = p + n * h;
        float d = min(map(s), s.y);
        occ += (h - d) * weight;
        weight *= 0.8;
    }
    return clamp(1.0 - 1.8 * occ, 0.0, 1.0);
}

// Integral of a square wave of period 2 that is +1 on [0, 1) and -1 on [1, 2): a triangle wave.
vec2 squareWaveIntegral(vec2 x)
{
    return 1.0 - abs(fract(x * 0.5) * 2.0 - 1.0);
}

// Checkerboard with unit squares, box-filtered over a footprint of width w (no moire far away):
// 0 on one colour, 1 on the other, 0.5 where the squares are too small to resolve.
float checker(vec2 p, float w)
{
    vec2 s = (squareWaveIntegral(p + 0.5 * w) - squareWaveIntegral(p - 0.5 * w)) / w;
    return 0.5 - 0.5 * s.x * s.y;
}

vec3 sky(vec3 rd, vec3 sun)
{
    float up = max(rd.y, 0.0);
    vec3 col = mix(SKY_HORIZON, SKY_ZENITH, 1.0 - exp(-5.0 * up));
    float mu = max(dot(rd, sun), 0.0);
    col += vec3(1.0, 0.75, 0.45) * (0.25 * pow(mu, 6.0) + 0.6 * pow(mu, 90.0));
    col += vec3(9.0, 8.0, 6.5) * smoothstep(0.9997, 0.99985, mu);   // the disc
    return col;
}

// ---- image --------------------------------------------------------------------------
vec3 render(vec3 ro, vec3 rd, float pixelAngle)
{
    vec3 sun = normalize(SUN_DIR);
    vec3 skyCol = sky(rd, sun);

    float tFloor = rd.y < 0.0 ? -ro.y / rd.y : 1e9;

    // march the objects only inside their bounding box, and only up to the floor
    float tHit = -1.0;
    vec2 span = rayBox(ro, rd, BOUND_MIN, BOUND_MAX);
    if (span.x < span.y && span.y > 0.0)
    {
        float t = max(span.x, 0.0);
        float tEnd = min(span.y, tFloor);
        for (int i = ZERO; i < MAX_STEPS; i++)
        {
            float d = map(ro + rd * t);
            float eps = HIT_PIXELS * pixelAngle * t;            // relative: a fraction of a pixel
            if (d < eps) { tHit = t; break; }
            // budget spent while grazing a surface: within two pixels counts as a hit
            if (i == MAX_STEPS - 1 && d < 6.0 * eps) tHit = t;
            t += d;
            if (t > tEnd) break;
        }
    }

    bool onFloor = tHit < 0.0;
    if (onFloor && tFloor > 1e8) return skyCol;
    float t = onFloor ? tFloor : tHit;
    vec3 p = ro + rd * t;
    float footprint = pixelAngle * t;

    vec3 n, albedo;
    float shine;
    if (onFloor)
    {
        n = vec3(0.0, 1.0, 0.0);
        float w = footprint / max(-rd.y, 0.02);          // footprint stretched along the view
        float c = checker(p.xz * 1.25, 1.25 * w);
        albedo = mix(vec3(0.36, 0.34, 0.31), vec3(0.28, 0.27, 0.25), c);
        shine = 0.25;
    }
    else
    {
        n = calcNormal(p, max(0.5 * footprint, 1e-4));
        albedo = material(p);
        shine = 1.0;
    }

    // sun: shadow ray only where it can cross the bounding box
    float dif = max(dot(n, sun), 0.0);
    float sha = 1.0;
    vec3 ps = p + n * 0.01;
    vec2 sspan = rayBox(ps, sun, BOUND_MIN, BOUND_MAX);
    if (dif > 0.0 && sspan.x < sspan.y && sspan.y > 0.0)
        sha = softShadow(ps, sun, max(sspan.x, 0.01), sspan.y);

    float occ = insideBound(p, 0.6) ? ambientOcclusion(p, n) : 1.0;

    float fre = clamp(1.0 + dot(n, rd), 0.0, 1.0);
    fre = fre * fre * fre * fre * fre;
    vec3 hv = sun - rd;                                      // half vector (Blinn)
    hv /= max(length(hv), 1e-6);
    float spe = pow(max(dot(n, hv), 0.0), 40.0) * dif * sha * (0.04 + 0.96 * fre);
    float bounceDir = max(dot(n, normalize(vec3(-sun.x, 0.0, -sun.z))), 0.0);

    vec3 light = SUN_COL * dif * sha;
    light += mix(SKY_HORIZON, SKY_ZENITH, 0.6) * 0.8 * (0.6 + 0.4 * n.y) * occ;   // sky dome
    light += vec3(0.40, 0.32, 0.24) * 0.45 * bounceDir * occ;           // warm fill from the floor
    vec3 col = albedo * light;
    col += shine * SUN_COL * spe;
    col += shine * SKY_HORIZON * 0.35 * fre * occ;                      // rim of sky light

    // distance haze blends the floor into the horizon
    float haze = 1.0 - exp(-0.0006 * t * t);
    return mix(col, skyCol, haze);
}

// Tone map and gamma for one sample (linear radiance in, display value out).
vec3 toDisplay(vec3 col)
{
    col = col * (1.0 + col / 6.25) / (1.0 + col);                 // Reinhard, white at 2.5
    col = pow(clamp(col, 0.0, 1.0), vec3(1.0 / 2.2));             // gamma
    return mix(col, col * col * (3.0 - 2.0 * col), 0.3);          // a touch of contrast
}

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    float pixelAngle = 2.0 / (iResolution.y * FOCAL);

    // slow orbit; a held mouse button takes over the angle and the height
    float angle = 0.12 * iTime;
    float height = 1.35 + 0.25 * sin(0.17 * iTime);
    if (iMouse.z > 0.0)
    {
        angle = 6.2831853 * iMouse.x / iResolution.x;
        height = 0.3 + 3.5 * iMouse.y / iResolution.y;
    }
    vec3 ro = vec3(4.9 * sin(angle), height, 4.9 * cos(angle));
    vec3 target = vec3(0.0, 0.75, 0.0);
    vec3 fw = normalize(target - ro);
    vec3 rt = normalize(cross(fw, vec3(0.0, 1.0, 0.0)));
    vec3 up = cross(rt, fw);

    // AA x AA samples on a regular grid inside the pixel, averaged after tone mapping
    vec3 col = vec3(0.0);
    for (int i = ZERO; i < AA * AA; i++)
    {
        vec2 offset = (vec2(float(i % AA), float(i / AA)) + 0.5) / float(AA) - 0.5;
        vec2 uv = (2.0 * (fragCoord + offset) - iResolution.xy) / iResolution.y;
        vec3 rd = normalize(uv.x * rt + uv.y * up + FOCAL * fw);
        col += toDisplay(render(ro, rd, pixelAngle));
    }
    col /= float(AA * AA);

    vec2 v = fragCoord / iResolution.xy - 0.5;
    col *= 1.0 - 0.35 * dot(v, v);                                // gentle vignette
    // a little noise against banding in the 8-bit sky gradient
    uvec2 px = uvec2(fragCoord);
    uint hash = px.x * 1973u + px.y * 9277u + 26699u;
    hash = (hash ^ (hash >> 15)) * 0x2c1b3c6du;
    hash = (hash ^ (hash >> 12)) * 0x297a2d39u;
    hash ^= hash >> 15;
    col += (float(hash & 0xffffu) / 65535.0 - 0.5) / 255.0;

    fragColor = vec4(col, 1.0);
}
