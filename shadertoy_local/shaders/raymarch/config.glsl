// Marching settings, the map() declaration and the pixel footprint shared by raymarch/ and lighting/.
// Every knob is an #ifndef default: #define it before the include, or pass -D NAME=VALUE, to change it.
// The user writes float map(vec3 p) (or, with RM_MATERIAL defined, vec2 map(vec3 p) = (distance, material)).
#ifndef RAYMARCH_CONFIG_GLSL
#define RAYMARCH_CONFIG_GLSL

// Step budget of one primary march (a ray grazing a floor at 1 degree needs 211 at the default threshold).
#ifndef RM_MAX_STEPS
#define RM_MAX_STEPS 256
#endif
// Ray interval searched by rmMarch (rmMarchRange takes its own).
#ifndef RM_TMIN
#define RM_TMIN 0.0
#endif
#ifndef RM_TMAX
#define RM_TMAX 100.0
#endif
// Over-relaxation factor (Keinert 2014): steps of omega * d, undone when the bounding spheres stop overlapping.
// 1.0 is classic sphere tracing.
#ifndef RM_OMEGA
#define RM_OMEGA 1.2
#endif
// Hit test: |d| < RM_EPS_PIXELS pixel footprints at t, and never below RM_EPS_MIN or RM_EPS_ULPS ulps of |p|
// (a smaller threshold cannot be resolved in float32 and would stall the ray). 0.1 was chosen by the sweep of
// benchmarks/accuracy_sweep.py: 0.5 dilates silhouettes by half a pixel (depth and PSNR errors at every edge).
#ifndef RM_EPS_PIXELS
#define RM_EPS_PIXELS 0.1
#endif
#ifndef RM_EPS_MIN
#define RM_EPS_MIN 1e-6
#endif
#ifndef RM_EPS_ULPS
#define RM_EPS_ULPS 8.0
#endif
// Steps are RM_STEP_SCALE * d: set it to 1/L for a field with Lipschitz constant L > 1 (twist, displacement).
#ifndef RM_STEP_SCALE
#define RM_STEP_SCALE 1.0
#endif
// 1: a ray that starts inside (d(ro) < 0) marches on -d to the inner wall. 0: it stops at once, as a hit.
#ifndef RM_INSIDE
#define RM_INSIDE 1
#endif
// What a march that runs out of steps returns: a miss, a hit at the last t, or the best candidate (the sample
// with the smallest |d| per hit threshold, accepted when below RM_BEST_ACCEPT thresholds). A generous acceptance
// (20) put hits beside objects where grazing rays ran out of steps next to them.
#define RM_BUDGET_MISS 0
#define RM_BUDGET_LAST 1
#define RM_BUDGET_BEST 2
#ifndef RM_BUDGET_POLICY
#define RM_BUDGET_POLICY RM_BUDGET_BEST
#endif
#ifndef RM_BEST_ACCEPT
#define RM_BEST_ACCEPT 4.0
#endif
// Focal length of the camera (camera.glsl's rays: uv in [-1, 1] vertically, rd = normalize(vec3(uv, focal))),
// which sets the angle one pixel subtends; define RM_PIXEL_ANGLE directly for another camera.
#ifndef RM_FOCAL
#define RM_FOCAL 2.5
#endif
#ifndef RM_PIXEL_ANGLE
#define RM_PIXEL_ANGLE (2.0 / (RM_FOCAL * iResolution.y))
#endif

// A zero the compiler cannot see through: loops from it are not unrolled, so map() is not inlined per tap.
#define RM_ZERO min(iFrame, 0)

#ifdef RM_MATERIAL
vec2 map(vec3 p);
#else
float map(vec3 p);
#endif

// Counters for the debug views and accuracy harnesses: map() evaluations in this pixel, by the library (counted
// only with RM_DEBUG defined, so an ordinary render does no bookkeeping per step).
int rmEvals = 0;
float rmLastMaterial = 0.0;

// map() as the library calls it: counted, and reduced to the distance.
float rmMap(vec3 p)
{
#ifdef RM_DEBUG
    rmEvals++;
#endif
#ifdef RM_MATERIAL
    vec2 dm = map(p);
    rmLastMaterial = dm.y;
    return dm.x;
#else
    return map(p);
#endif
}

// Width of one pixel at distance t along a primary ray.
float rmFootprint(float t)
{
    return t * RM_PIXEL_ANGLE;
}

// The smallest distance float32 can resolve around p, times `ulps`.
float rmUlpFloor(vec3 p, float ulps)
{
    return ulps * 1.1920929e-7 * max(length(p), 1.0);
}

// Hit threshold at t for the sample point p.
float rmHitEps(float t, vec3 p)
{
    return max(RM_EPS_PIXELS * rmFootprint(t), max(RM_EPS_MIN, rmUlpFloor(p, RM_EPS_ULPS)));
}

#endif
