// opRound and opOnion: modifiers of one distance d. float opRound(float d, float r): the shape grown
// by r, edges rounded (d - r). float opOnion(float d, float t): a shell of thickness 2t around the
// surface (|d| - t). Both are 1-Lipschitz (bounds) when d is; exact outside when d is exact, and inside
// too for convex shapes (opRound) or where the shape is thicker than 2t (opOnion).
#ifndef SDF_ROUND_ONION_GLSL
#define SDF_ROUND_ONION_GLSL

// Grows the shape by r: sdBox(p, b) - r is the lecture's rounded box, sdRoundBox(p, b + r, r).
// Inside, at concave edges, the true depth can exceed d - r (a bound there).
float opRound(float d, float r)
{
    return d - r;
}

// Hollows the shape: the walls reach t on both sides of d's surface. Nest it for more layers,
// e.g. opOnion(opOnion(d, 0.1), 0.03).
float opOnion(float d, float t)
{
    return abs(d) - t;
}

#endif
