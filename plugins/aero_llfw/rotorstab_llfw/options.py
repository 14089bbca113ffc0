"""The options of the ``llfw`` fidelity (JSON Schema properties) and the wake models they configure.

See ``docs/llfw.md`` for the choices behind the defaults.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rotorstab.kinematics import OperatingCondition
from rotorstab.rotor import Rotor

from .free_wake_simulation import WakeSettings
from .lifting_line import BladeGeometry
from .wake import CoreModel

__all__ = ["OPTIONS", "wake_settings", "core_model", "summation"]

OPTIONS: dict[str, Any] = {
    "n_panels": {"type": "integer", "minimum": 2, "default": 12,
                 "description": "spanwise lifting-line panels per blade"},
    "spacing": {"type": "string", "enum": ["uniform", "cosine", "tip"], "default": "uniform",
                "description": "spanwise panel spacing: uniform, cosine (refined at root and tip) or tip (half "
                               "cosine). Refined panels put control points next to the rolling-up trailed "
                               "filaments: their loads become erratic and the response nonlinear"},
    "azimuth_step": {"type": "number", "exclusiveMinimum": 0, "maximum": 45, "default": 10.0,
                     "description": "azimuth step of the steady (hover) time marching (degree)"},
    "near_wake_revolutions": {"type": "number", "minimum": 0, "default": 4.0,
                              "description": "age at which lattice panels become particles (revolutions); with "
                                             "near_wake_depth a backstop"},
    "near_wake_depth": {"type": "number", "minimum": 0, "default": 0.0,
                        "description": "with far_wake: cylinder, the lattice is kept to the age at which its rows' "
                                       "mean height first lies this deep below the disk, followed by at most one "
                                       "row per step (rotor radii; 0, the default: by age only; measured in "
                                       "docs/llfw.md: not yet converged in the kept wake either)"},
    "panels_per_particle": {"type": "integer", "minimum": 1, "default": 3,
                            "description": "adjacent spanwise lattice panels merged into one particle (3 of "
                                           "12: particles a fifth of the radius wide; docs/llfw.md)"},
    "particle_max_age_revolutions": {"type": "number", "minimum": 0, "default": 20.0,
                                     "description": "particles older than this are removed (revolutions); with "
                                                    "the far-wake closure a backstop for wakes that descend "
                                                    "too slowly to reach far_wake_depth (near zero thrust)"},
    "far_wake": {"type": "string", "enum": ["cylinder", "none"], "default": "cylinder",
                 "description": "hover far-wake closure: particles deeper than far_wake_depth are removed and a "
                                "semi-infinite vortex cylinder of momentum-theory strength continues the wake "
                                "below (docs/llfw.md); none: the wake ends where particles reach their age limit"},
    "far_wake_depth": {"type": "number", "exclusiveMinimum": 0, "default": 2.0,
                       "description": "depth below the disk where the free wake ends and the far-wake cylinder "
                                      "starts (rotor radii)"},
    "free_wake_revolutions": {"type": "number", "minimum": 0, "default": 4.0,
                              "description": "with far_wake: cylinder, particles older than this leave free "
                                             "convection and descend with the far-wake slipstream, blended over "
                                             "one revolution (revolutions); with near_wake_depth counted from the "
                                             "lattice's end (free for free_wake_revolutions - "
                                             "near_wake_revolutions after it)"},
    "free_wake_depth": {"type": "number", "minimum": 0, "default": 0.0,
                        "description": "with far_wake: cylinder, particles deeper than this below the disk leave "
                                       "free convection and descend with the far-wake slipstream, blended over "
                                       "free_wake_blend_depth (rotor radii; 0, the default: by age only)"},
    "free_wake_blend_depth": {"type": "number", "exclusiveMinimum": 0, "default": 0.25,
                              "description": "depth over which particles are blended from free convection into "
                                             "the far-wake descent (rotor radii)"},
    "root_vortex": {"type": "string", "enum": ["free", "hub"], "default": "hub",
                    "description": "with far_wake: cylinder, hub: the lattice's root vortex is drawn onto the rotor "
                                   "axis from root_merge_revolutions on (e-folding time a quarter of that) and the "
                                   "far-wake closure carries it on as a semi-infinite hub vortex (Joukowski); "
                                   "free: left free (the default of llfw 0.4.0 and earlier; docs/llfw.md)"},
    "far_wake_descent": {"type": "string", "enum": ["slipstream", "local", "accelerating"],
                         "default": "accelerating",
                         "description": "with far_wake: cylinder, the descent of the particles past the free wake: "
                                        "slipstream, the far wake's tip-vortex speed gamma/2 for all (the default of "
                                        "llfw 0.4.0 and earlier); local, per panel group the mean descent of its "
                                        "free particles in their last free revolution; accelerating, that descent "
                                        "growing below the group's hand-over depth as the slipstream's axial "
                                        "velocity of momentum theory: "
                                        "the kept wake converged (docs/llfw.md)"},
    "far_wake_descent_relaxation": {"type": "number", "minimum": 0, "default": 8.0,
                                    "description": "with far_wake_descent local or accelerating, the time constant "
                                                   "of the exponential mean of each band's hand-over descent rate "
                                                   "(revolutions; 0: the rate of the step): taken afresh, the "
                                                   "hover thrust oscillated by about 6 % over 10-15 revolutions "
                                                   "(docs/llfw.md)"},
    "root_merge_revolutions": {"type": "number", "exclusiveMinimum": 0, "default": 1.0,
                               "description": "with root_vortex: hub, the age at which the root vortex starts "
                                              "to be drawn onto the axis (revolutions)"},
    "far_wake_contraction": {"type": "number", "exclusiveMinimum": 0, "maximum": 1, "default": 0.78,
                             "description": "far-wake cylinder radius over the rotor radius (Landgrebe 1972: 0.78)"},
    "particle_core_factor": {"type": "number", "exclusiveMinimum": 0, "default": 1.0,
                             "description": "particle core size over the size of its panel group (1)"},
    "particle_stretching": {"type": "boolean", "default": True,
                            "description": "integrate the vortex stretching of the particles"},
    "core_radius": {"type": "number", "exclusiveMinimum": 0, "default": 0.5,
                    "description": "initial Vatistas core radius of the wake filaments (fraction of chord); 0.5: "
                                   "the returning tip vortex passes the next blade smoothly at low thrust and 10 "
                                   "degree steps (docs/llfw.md)"},
    "turbulence_coefficient": {"type": "number", "minimum": 0, "default": 1e-4,
                               "description": "Squire's a1 in the core growth delta = 1 + a1 Gamma/nu (1)"},
    "wake_integration": {"type": "string", "enum": ["heun", "euler"], "default": "heun",
                         "description": "wake convection scheme: Heun predictor-corrector or explicit Euler"},
    "circulation_tolerance": {"type": "number", "exclusiveMinimum": 0, "default": 1e-6,
                              "description": "relative tolerance of the nonlinear circulation solve (1)"},
    "circulation_max_iterations": {"type": "integer", "minimum": 1, "default": 40,
                                   "description": "Newton iterations of the circulation solve per step"},
    "non_circulatory": {"type": "boolean", "default": True,
                        "description": "apparent-mass (non-circulatory) loads in time marching"},
    "steady_min_revolutions": {"type": "number", "minimum": 0, "default": 6.0,
                               "description": "minimum revolutions of the steady (hover) marching from rest"},
    "steady_max_revolutions": {"type": "number", "exclusiveMinimum": 0, "default": 60.0,
                               "description": "maximum revolutions of the steady marching"},
    "steady_warm_revolutions": {"type": "number", "minimum": 0, "default": 2.0,
                                "description": "with steady_warm_mode: march, minimum revolutions of the march "
                                               "of a deformed blade from the undeformed blade's wake"},
    "steady_remove_starting_vortex": {"type": "boolean", "default": True,
                                      "description": "march the steady state without the starting vortex of the "
                                                     "impulsive start (the lattice ends open, semi-infinite)"},
    "steady_warm_mode": {"type": "string", "enum": ["frozen", "march"], "default": "frozen",
                         "description": "steady() of a deformed blade starts from the free wake marched for the "
                                        "undeformed blade at the same condition: 'frozen' re-solves the bound "
                                        "circulation in that wake (strengths rescaled blade by blade, "
                                        "deterministic and smooth in the deformation, for the trim loop); 'march' "
                                        "marches the free wake again from it"},
    "steady_average_revolutions": {"type": "integer", "minimum": 1, "default": 4,
                                   "description": "revolutions at the end of the marching the steady loads are "
                                                  "averaged over, and the window of the stopping test (the free "
                                                  "wake's revolution means scatter by ~1 %)"},
    "steady_tolerance": {"type": "number", "exclusiveMinimum": 0, "default": 1e-2,
                         "description": "relative change between the mean thrust of the last "
                                        "steady_average_revolutions and of the as many before that ends the "
                                        "marching, once the kept wake is complete and, from rest, renewed "
                                        "(no particle shed before it was complete is left)"},
    "reference_subtraction": {"type": "boolean", "default": True,
                              "description": "simulation() also marches an unperturbed twin from the same wake and "
                                             "returns steady + (perturbed - twin) loads: removes the aperiodic "
                                             "free-wake scatter from the response (one twin per worker, shared by "
                                             "the runs of an identification)"},
    "perturbation_wake": {"type": "string", "enum": ["free", "reference", "frozen"], "default": "frozen",
                          "description": "the wake geometry of the identification runs: 'frozen' takes the periodic "
                                         "hover wake of the steady state, turning with the rotor (the frozen-wake "
                                         "linearisation; needs identification steps equal to azimuth_step); "
                                         "'reference' the free-wake geometry of an unperturbed twin marched from "
                                         "it; 'free' convects it freely. The strengths always respond to the "
                                         "motion (docs/llfw.md)"},
    "wake_update_interval": {"type": "integer", "minimum": 1, "default": 1,
                             "description": "full Biot-Savart update of the wake convection every this many steps; "
                                            "in between, lattice rows older than wake_update_fresh_revolutions move "
                                            "with their last velocity (1: every step, exact)"},
    "wake_update_fresh_revolutions": {"type": "number", "minimum": 0, "default": 0.5,
                                      "description": "age below which lattice rows are convected afresh every step "
                                                     "when wake_update_interval > 1 (revolutions)"},
    "fast_summation": {"type": "string", "enum": ["direct", "tree"], "default": "direct",
                       "description": "Biot-Savart sums: direct, or Barnes-Hut tree code"},
    "tree_opening_angle": {"type": "number", "exclusiveMinimum": 0, "maximum": 1, "default": 0.4,
                           "description": "Barnes-Hut opening criterion theta = cell size / distance"},
}


def wake_settings(o: dict[str, Any], rotor: Rotor, condition: OperatingCondition) -> WakeSettings:
    """The wake model of the options ``o`` for ``rotor`` at ``condition`` (ages in s, lengths in m)."""
    rev = 2.0 * np.pi / condition.rotor_speed
    radius = float(rotor.radius)
    return WakeSettings(
        near_wake_age=float(o["near_wake_revolutions"]) * rev,
        particle_max_age=float(o["particle_max_age_revolutions"]) * rev,
        panels_per_particle=int(o["panels_per_particle"]),
        particle_core_factor=float(o["particle_core_factor"]),
        particle_stretching=bool(o["particle_stretching"]),
        integration=str(o["wake_integration"]),
        circulation_tolerance=float(o["circulation_tolerance"]),
        circulation_max_iterations=int(o["circulation_max_iterations"]),
        non_circulatory=bool(o["non_circulatory"]),
        update_interval=int(o["wake_update_interval"]),
        fresh_age=float(o["wake_update_fresh_revolutions"]) * rev,
        far_wake_depth=None if o["far_wake"] == "none" else float(o["far_wake_depth"]) * radius,
        far_wake_radius=float(o["far_wake_contraction"]) * radius,
        free_age=None if o["far_wake"] == "none" else float(o["free_wake_revolutions"]) * rev,
        far_wake_blend=rev,
        near_wake_depth=_depth(o, "near_wake_depth", radius),
        free_depth=_depth(o, "free_wake_depth", radius),
        free_blend_depth=float(o["free_wake_blend_depth"]) * radius,
        root_merge_age=(float(o["root_merge_revolutions"]) * rev
                        if o["root_vortex"] == "hub" and o["far_wake"] != "none" else None),
        root_merge_time=0.25 * float(o["root_merge_revolutions"]) * rev,
        far_wake_descent=str(o["far_wake_descent"]),
        descent_relaxation_time=float(o["far_wake_descent_relaxation"]) * rev,
    )


def _depth(o: dict[str, Any], key: str, radius: float) -> float | None:
    """A depth option in metres, or None where it is off (0, or no far-wake closure)."""
    value = float(o[key])
    return None if o["far_wake"] == "none" or value <= 0.0 else value * radius


def core_model(o: dict[str, Any], geom: BladeGeometry, condition: OperatingCondition) -> CoreModel:
    """Vatistas cores of ``core_radius`` mean chords, growing with Squire's ``turbulence_coefficient``."""
    c_ref = float(np.mean(geom.chord))
    return CoreModel(float(o["core_radius"]) * c_ref, condition.kinematic_viscosity,
                     float(o["turbulence_coefficient"]))


def summation(o: dict[str, Any]):
    """The Barnes-Hut tree code of ``fast_summation: tree``, or None (direct sums)."""
    if o["fast_summation"] == "tree":
        from .tree_code import TreeSummation

        return TreeSummation(theta=float(o["tree_opening_angle"]))
    return None
