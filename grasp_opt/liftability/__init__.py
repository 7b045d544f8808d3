"""Liftability regions of planar objects (paper §2–2.5).

For a convex polygon resting on a horizontal support and touched by finger 1 (or by a flat
finger at contacts 1 and 5), partition the perimeter into the regions S, J, B3, B4 and T that
say what squeezing with finger 2 at each point does: slide out, jam, tip breaking support
contact 3 or 4, or translate off the support.

* :func:`two_point_regions` — exact closed-form two-point regions (eqs. 3–17);
* :func:`graphical_regions` — the graphical construction of §2.4, an independent method;
* :func:`three_point_regions` — three-point regions by combining two two-point grasps (eqs. 35–39);
* :func:`translation_region` — the three-point translation region from eq. 21;
* :func:`friction_translation_region` — §2.5: the conservative region (eq. 40) or the expanded one
  for a prescribed sliding direction;
* :func:`squeeze_outcome` — the forward object motion problem's verdict under squeezing.
"""

from .friction import friction_translation_region
from .grasp import EdgePoint, LiftabilityGrasp, PerimeterPoint, VertexPoint, normal_cone, place_on_edge, require_grasp
from .region_set import Label, LiftabilityRegions, RegionInterval
from .squeeze import SqueezeOutcome, squeeze_outcome, squeeze_problem
from .three_point import three_point_labels, three_point_regions, translation_region
from .two_point import two_point_labels, two_point_regions


def regions(grasp: LiftabilityGrasp) -> LiftabilityRegions:
    """The full frictionless regions of ``grasp``: three-point if it has a finger 5, else two-point."""
    require_grasp(grasp)
    return three_point_regions(grasp) if grasp.finger5 is not None else two_point_regions(grasp)


def graphical_regions(grasp: LiftabilityGrasp) -> LiftabilityRegions:
    """The regions by the graphical construction of §2.4 (:mod:`.graphical`, :mod:`.graphical_partition`)."""
    from .graphical_partition import graphical_partition

    require_grasp(grasp)
    return graphical_partition(grasp)


__all__ = [
    "EdgePoint", "Label", "LiftabilityGrasp", "LiftabilityRegions", "PerimeterPoint", "RegionInterval", "SqueezeOutcome",
    "VertexPoint", "friction_translation_region", "graphical_regions", "normal_cone", "place_on_edge", "regions",
    "squeeze_outcome", "squeeze_problem", "three_point_labels", "three_point_regions", "translation_region",
    "two_point_labels", "two_point_regions",
]
