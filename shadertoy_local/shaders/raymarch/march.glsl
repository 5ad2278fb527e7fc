// RMHit rmMarch(vec3 ro, vec3 rd), rmMarchRange(ro, rd, tmin, tmax) and rmMarchSpan (with a step budget, for
// intervals): sphere tracing of the user's map() with over-relaxation and its overlap check (Keinert 2014), a hit
// test in pixel footprints, inside start by sign tracking, a step scale for non-Lipschitz fields and a policy for
// an exhausted step budget (config.glsl).
#ifndef RAYMARCH_MARCH_GLSL
#define RAYMARCH_MARCH_GLSL

#include "config.glsl"

struct RMHit {
    bool hit;         // a surface was reached within [tmin, tmax]
    float t;          // where: distance along rd (on a miss, where the march stopped)
    int steps;        // map() evaluations of this march
    float d;          // map() at the deciding sample, signed as the scene's (negative inside); a hit's t
                      // is that sample's t plus one final safe step of d
    bool exhausted;   // the step budget ran out before the ray hit or left [tmin, tmax]
    bool inside;      // the ray started inside a solid and marched to its inner wall
    float material;   // map(p).y at t with RM_MATERIAL, else 0
    float closest;    // the smallest map() the march saw (scene units): how near a miss came (outlines)
};

// The first march of a pixel, kept for the debug views (debug.glsl) when RM_DEBUG is defined.
RMHit rmPrimary = RMHit(false, 0.0, 0, 0.0, false, false, 0.0, 1e30);
bool rmHasPrimary = false;

// Secant steps per hit (RM_REFINE map() calls). A hit threshold of a fraction of a pixel leaves the hit up to
// d / sin(angle) short of the surface along a grazing ray (25 pixels at 1 degree); the distance closes almost
// linearly along the ray, so the secant through the last two samples lands on the surface, and it is kept only if
// it lands closer. Without a previous sample, the one plain step of d that is always safe.
#ifndef RM_REFINE
#define RM_REFINE 3
#endif
// The longest secant step, in units of the distance at the hit: a longer jump along a ray that only grazes a
// bump or a thin part could pass through it (measured with 16: rays ended past the first surface on a displaced
// sphere and on fractals). 8 (three steps) corrects rays from about 5 degrees of incidence, in part below.
#ifndef RM_REFINE_JUMP
#define RM_REFINE_JUMP 8.0
#endif

// (ta, da), (tb, db): the last two samples, distances in the march's sense (side * map()).
float rmRefineHit(vec3 ro, vec3 rd, float side, float ta, float da, float tb, float db, bool havePrevious,
                  inout int steps)
{
    float best = tb + db;        // d is a bound along any direction: this never passes the surface
    float bestD = abs(db);
    if (!havePrevious) return best;
    for (int k = RM_ZERO; k < RM_REFINE; k++) {
        float closing = da - db;             // how much nearer the surface got from a to b
        if (closing <= 0.0 || tb <= ta) break;
        float tc = min(tb + db * (tb - ta) / closing, tb + RM_REFINE_JUMP * abs(db));
        float dc = side * rmMap(ro + rd * tc);
        steps++;
        if (abs(dc) >= bestD) break;
        best = tc;
        bestD = abs(dc);
        ta = tb;
        da = db;
        tb = tc;
        db = dc;
    }
    return best;
}

// The pixel's first march, for the debug views: rmKeepPrimary keeps the first one reported (rmMarch and
// rmMarchBounded report theirs), rmReplacePrimary puts h in its place (a hit finished in closed form, like an
// analytic floor behind a march that missed).
void rmKeepPrimary(RMHit h)
{
#ifdef RM_DEBUG
    if (!rmHasPrimary) {
        rmPrimary = h;
        rmHasPrimary = true;
    }
#endif
}

void rmReplacePrimary(RMHit h)
{
#ifdef RM_DEBUG
    rmPrimary = h;
    rmHasPrimary = true;
#endif
}

// One sphere-traced span [tmin, tmax] with at most `budget` map() calls. mayStartInside: a negative distance at
// tmin means the ray starts inside a solid (RM_INSIDE); a span that starts at a bound's entry point passes false:
// there a negative d is the float32 residual of a surface touching the bound, or a surface crossed before the
// span began, and either way the hit is at tmin.
RMHit rmMarchSpan(vec3 ro, vec3 rd, float tmin, float tmax, int budget, bool mayStartInside)
{
    RMHit res = RMHit(false, tmin, 0, 0.0, true, false, 0.0, 1e30);
    float side = 1.0;                 // -1 when marching out from inside
    float omega = RM_OMEGA;
    float t = tmin;
    float lastT = tmin;               // the last sample whose sphere is trusted, and its safe radius
    float lastR = 0.0;
    float lastD = 0.0;                // side * map() there, unscaled (for the secant refinement)
    float stepLen = 0.0;              // length of the step that led to t
    float bestT = tmin;               // the best candidate so far: smallest |d| per hit threshold
    float bestRatio = 1e30;
    float bestD = 0.0;
    float bestMaterial = 0.0;
    for (int i = RM_ZERO; i < budget; i++) {
        if (t > tmax) {
            if (omega > 1.0 && stepLen > lastR) {
                // An over-relaxed step left the span: it may have jumped a surface just inside its end, which the
                // overlap check below would have caught had the span gone on. Take the plain step instead.
                omega = 1.0;
                t = lastT + lastR;
                stepLen = lastR;
                if (t <= tmax) continue;
            }
            res.exhausted = false;
            break;
        }
        vec3 p = ro + rd * t;
        float d = rmMap(p);
        res.steps++;
        res.closest = min(res.closest, d);
        if (i == 0 && d < 0.0) {
            if (RM_INSIDE != 0 && mayStartInside) {
                side = -1.0;
                res.inside = true;
            } else {   // inside, but no inner wall wanted (or the surface was crossed before the span): a hit here
                res = RMHit(true, t, 1, d, false, false, rmLastMaterial, d);
                break;
            }
        }
        float r = side * d * RM_STEP_SCALE;      // safe radius: positive ahead of the surface
        if (omega > 1.0 && abs(r) + lastR < stepLen) {
            // The spheres at lastT and t do not overlap: the long step may have jumped a surface. Go back and
            // take a plain step; over-relaxation stays off for the rest of this ray.
            omega = 1.0;
            t = lastT + lastR;
            stepLen = lastR;
            continue;
        }
        float eps = rmHitEps(t, p);
        float ratio = abs(d) / eps;
        if (ratio < bestRatio) {
            bestRatio = ratio;
            bestT = t;
            bestD = d;
            bestMaterial = rmLastMaterial;
        }
        if (ratio < 1.0) {
            res = RMHit(true, t, res.steps, d, false, res.inside, rmLastMaterial, res.closest);
            res.t = rmRefineHit(ro, rd, side, lastT, lastD, t, side * d, res.steps > 1, res.steps);
            break;
        }
        lastT = t;
        lastD = side * d;
        lastR = abs(r);
        stepLen = omega * r;
        t += stepLen;
    }
    if (res.exhausted) {
#if RM_BUDGET_POLICY == RM_BUDGET_LAST
        res.hit = t <= tmax;
        res.t = t;
        res.d = rmMap(ro + rd * t);
        res.steps++;
        res.material = rmLastMaterial;
#elif RM_BUDGET_POLICY == RM_BUDGET_BEST
        res.hit = bestRatio < RM_BEST_ACCEPT;
        res.t = bestT;
        res.d = bestD;
        res.material = bestMaterial;
#else
        res.t = t;
#endif
    } else if (!res.hit) {
        res.t = t;
    }
    return res;
}

RMHit rmMarchRange(vec3 ro, vec3 rd, float tmin, float tmax)
{
    RMHit res = rmMarchSpan(ro, rd, tmin, tmax, RM_MAX_STEPS, true);
    rmKeepPrimary(res);
    return res;
}

RMHit rmMarch(vec3 ro, vec3 rd)
{
    return rmMarchRange(ro, rd, RM_TMIN, RM_TMAX);
}

#endif
