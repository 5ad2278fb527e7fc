"""What a compiled scene's bounded march may skip, decided from the scene at compile time (bounds.py gives each
object's bound):

- per object, when map() must evaluate it (bounds.py proves each rule): a union term where the bound's distance
  is below max(d + 4k, 0) (d the running distance, k the smooth radius: the quadratic blend acts only where
  |d1 - d2| < 4k, and the bound says nothing inside itself), a cut where it is below max(4k - d, 0), and an
  intersection always (skipping it cannot give the exact value);
- the regions where the scene's field differs from its floor plane (or from empty space when there is no floor):
  primary, shadow and AO rays are marched only inside them, and everything outside is the floor, in closed form,
  or the sky. A union adds its bound grown by 4k (the blend changes the field only where the object is below the
  result + 4k), a cut adds its own, grown by 4k, only when it carves the floor, an intersection clips every region
  to its bound and
  ends the floor as an infinite plane. An unbounded object (repetition, an infinite primitive) leaves the scene
  unbounded: rays are marched whole, as without bounds, and only the per-object skipping remains.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shadertoy_local.scene.bounds import Bound, object_bound
from shadertoy_local.scene.model import Scene


@dataclass(frozen=True)
class ObjectPlan:
    bound: Bound | None    # None: evaluated everywhere
    rule: str              # "union": evaluate where bound distance < slope * max(d + margin, 0); "cut": where
                           # < slope * max(margin - d, 0); "always"
    margin: float


@dataclass(frozen=True)
class ScenePlan:
    objects: tuple[ObjectPlan, ...]
    regions: tuple[Bound, ...] | None   # None: unbounded, rays are marched whole
    analytic_floor: bool                # the floor is an infinite plane outside the regions: hit in closed form
    notes: tuple[str, ...]              # why a part is marched whole, for the generated code's header

    @property
    def skippable(self) -> tuple[int, ...]:
        """The indices of the objects map() may skip by their bounds, in order (the generated BOUND_* arrays)."""
        return tuple(i for i, o in enumerate(self.objects) if o.bound is not None and o.rule != "always")


def plan_scene(scene: Scene) -> ScenePlan:
    floor = scene.floor.enabled          # the floor is still the whole plane (no intersection has clipped it)
    regions: list[Bound] | None = []
    notes: list[str] = []
    objects: list[ObjectPlan] = []
    for i, obj in enumerate(scene.objects):
        bound = object_bound(obj, scene.defines)
        k4 = 4.0 * obj.smooth
        if bound is None:
            notes.append(f"object {i} ({obj.shape.name}{', repeated' if obj.repeat else ''}) has no bound")
        if obj.op == "union":
            objects.append(ObjectPlan(bound, "union", k4) if bound else ObjectPlan(None, "always", 0.0))
            if bound is None:
                regions = None
            elif regions is not None:
                regions.append(bound.grown(k4))
        elif obj.op == "subtraction":
            objects.append(ObjectPlan(bound, "cut", k4) if bound else ObjectPlan(None, "always", 0.0))
            if floor:   # the cut carves the floor: there the floor is no longer the plane
                if bound is None:
                    regions = None
                elif regions is not None:
                    regions.append(bound.grown(k4))
        else:
            objects.append(ObjectPlan(bound, "always", 0.0))
            if bound is not None:
                if floor or regions is None:
                    regions = [bound]     # what is left of everything before lies inside the bound
                else:
                    regions = [c for c in (r.intersect(bound) for r in regions) if c is not None]
                floor = False
            elif floor:
                regions = None            # the floor may be cut anywhere
                floor = False
    if scene.floor.enabled and not floor:
        notes.append("an intersection ends the floor as a plane, so it is marched")
    return ScenePlan(tuple(objects), None if regions is None else tuple(regions), floor and regions is not None,
                     tuple(notes))


@dataclass(frozen=True)
class BoundChoice:
    mode: str      # "span", "regions" or "off" (model.BOUND_MODES without "auto")
    reason: str    # why, for the generated code's header


def choose_bounds(scene: Scene, plan: ScenePlan) -> BoundChoice:
    """How the compiled scene uses its bounds: the scene's `[march] bounds`, or for "auto" the cost model below,
    from GPU measurements (BENCHMARKS.md, "GPU-first marching"). On the GPU a ray's
    cost is its warp's slowest lane, and per-step bookkeeping is paid by every lane: a bounded march wins where it
    removes whole stretches of marching for every ray, and loses where the rays start inside the bounds anyway.
    - no regions (an object without a bound), or a floor that is marched: nothing to clip rays to, so "off";
    - the camera inside a region: every primary ray starts in a bound and is marched from t = 0 whatever, and
      the bound tests cost more than they save (the camera-inside room: 0.92x of "off" on an H100);
    - otherwise "span": one march per primary ray from its first entry into a region to its last exit. It was
      faster than "regions" (each interval marched apart), or within 1 %, on every bounded scene measured, under
      both pipelines, and the per-object near() tests that "regions" adds to map() cost the GPU more than the
      map() calls they save."""
    asked = scene.march.bounds
    if asked == "off":
        return BoundChoice("off", 'the scene asks for bounds = "off"')
    whole = None   # why no ray can be clipped to the regions, if none can
    if plan.regions is None:
        whole = "; ".join(plan.notes) + ": no region to clip rays to"
    elif plan.analytic_floor and not scene.floor.closed_form:
        whole = "the floor is marched ([floor] closed_form = false), and it lies on every ray"
    if asked == "regions":   # map() may still skip far objects where the rays are marched whole
        return BoundChoice("regions", 'the scene asks for bounds = "regions"'
                           + (f" (rays marched whole: {whole})" if whole else ""))
    if plan.regions is None or whole:
        return BoundChoice("off", whole or "")
    if asked == "span":
        return BoundChoice("span", 'the scene asks for bounds = "span"')
    camera = np.asarray([scene.camera.position], dtype=np.float64)
    inside = [i for i, r in enumerate(plan.regions) if r.distance(camera)[0] <= 0.0]
    if inside:
        return BoundChoice("off", f"the camera is inside region {inside[0]}: every primary ray would be marched from "
                                  "its start, and the bound tests cost more than they save")
    return BoundChoice("span", "the camera is outside every region: each primary ray is marched from where it "
                               "first enters a region to where it last leaves one")
