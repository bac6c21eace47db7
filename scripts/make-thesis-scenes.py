#!/usr/bin/env python3
"""Writes models/scenes/<test>.json: the thesis's seven test models (chapter 8) as scene files.

They are the scenes that models/thesis.cpp builds in C++ (the equivalence test,
tests/models/scene_test.cpp, runs both and requires identical results), with the same parameters,
defaults, units and ranges, so that `--set` reaches the same names. Rerun after changing them:
  python3 scripts/make-thesis-scenes.py
"""
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "models", "scenes")


def param(value, unit, doc, lo, hi, lo_open=False, whole=False, words=None):
    p = {"value": value, "unit": unit, "doc": doc, "min": lo, "max": hi}
    if lo_open:
        p["min_open"] = True
    if whole:
        p["whole"] = True
    if words:
        p["words"] = words
    return p


# beam_params(false) and modal_param_specs() of models/thesis.cpp and models/registry.cpp
PARAMETERS = {
    "L": param(1.0, "m", "beam length", 1e-6, 1e3),
    "h": param(0.05, "m", "section height (along y)", 1e-6, 10.0),
    "w": param(0.05, "m", "section width (along z)", 1e-6, 10.0),
    "E": param(70e9, "Pa", "Young's modulus", 1.0, 1e13),
    "G": param(26e9, "Pa", "shear modulus", 1.0, 1e13),
    "rho": param(2700.0, "kg/m3", "density", 1e-3, 1e5),
    "nelm": param(5, "1", "number of beam elements (per segment)", 1, 1000, whole=True),
    "segments": param(1, "1", "FFRF sub-beams of L/segments in a chain, for large rotations "
                      "(each keeps |θ| < 0.1 rad)", 1, 1000, whole=True),
    "material_damping": param(0, "1", "1: strain-rate damping C = a2*K, zeta at f1 (a material "
                              "property); 0: the thesis's Rayleigh C = a1*m_ff + a2*K relative "
                              "to frame_a, zeta at f1 and f2", 0, 1, whole=True),
    "exact_port": param(0, "1", "1: frame_b's torque enters as H(theta)^T*t_b, exact power; 0: "
                        "as T_rel^T*t_b, the thesis's (42), linear statics for loads fixed in "
                        "frame_a", 0, 1, whole=True),
    "zeta": param(0.11771, "1", "damping ratio at f1 (and f2 when material_damping = 0); 0: "
                  "none", 0.0, 10.0),
    "f1": param(41.13, "Hz", "frequency where the damping ratio is zeta (first bending mode)",
                0.0, 1e9, lo_open=True),
    "f2": param(712.8, "Hz", "second frequency of the Rayleigh fit, > f1 (first torsion mode; "
                "material_damping = 0 only)", 0.0, 1e9, lo_open=True),
    "scale": param(1.0, "1", "factor on every load (for the proportionality tests)", -1e3, 1e3),
    "modes": param(0, "1", "0: the full FE beam; n >= 1: frame_b's 6 static modes and n normal "
                   "modes (Craig-Bampton); auto: the fewest meeting mode_tol", -1, 6000,
                   whole=True, words={"auto": -1}),
    "f_max": param(0.0, "Hz", "> 0, with modes = 0: a modal beam keeping every normal mode "
                   "(frame_b held) up to f_max", 0.0, 1e9),
    "quasi_static": param(0, "1", "1, with modes = 0: the interior's axial and torsion dofs "
                          "condensed statically (no dynamics of their own)", 0, 1, whole=True),
    "mode_tol": param(1e-3, "1", "modes = auto: the target of its two truncation estimates "
                      "(static correction, frequency), relative", 1e-12, 0.5),
}

BEAM = {
    "L": "L", "nelm": "nelm", "E": "E", "G": "G", "rho": "rho",
    "section": {"rectangle": {"h": "h", "w": "w"}},
    "damping": {"zeta": "zeta", "f1": "f1", "f2": "f2", "material": "material_damping"},
    "exact_torque_port": "exact_port", "segments": "segments",
    "modes": "modes", "f_max": "f_max", "mode_tol": "mode_tol", "quasi_static": "quasi_static",
}

SOLVER = {"t_end": 1.0, "dt_out": 1e-3, "rtol": 1e-7, "atol": 1e-10}


def scaled(v):
    return 0 if v == 0 else f"{v}*scale"


def loaded(name, description, force, torque, gravity):
    return {
        "flexframe_scene": 1,
        "name": name,
        "description": description,
        "parameters": PARAMETERS,
        "components": [
            {"name": "world", "type": "World",
             "params": {"g": [0, -9.81, 0] if gravity else [0, 0, 0]}},
            {"name": "clamp", "type": "Fixed"},
            {"name": "beam", "type": "DynBeam", "params": BEAM},
            {"name": "force", "type": "WorldForce", "params": {"force": [scaled(v) for v in force]}},
            {"name": "torque", "type": "WorldTorque",
             "params": {"torque": [scaled(v) for v in torque]}},
        ],
        "connections": [["clamp.frame_b", "beam.frame_a"], ["beam.frame_b", "force.frame_b"],
                        ["beam.frame_b", "torque.frame_b"]],
        "solver": SOLVER,
    }


def translation(name, axis):
    return {
        "flexframe_scene": 1,
        "name": name,
        "description": "prismatic joint drives frame_a with 0.1·sin(2π·10·t) m along world " +
                       name[-1],
        "parameters": PARAMETERS,
        "components": [
            {"name": "world", "type": "World", "params": {"g": [0, 0, 0]}},
            {"name": "slider", "type": "Prismatic",
             "params": {"n": axis, "motion": {"sine": {"amplitude": "0.1*scale", "freq": 10}}}},
            {"name": "beam", "type": "DynBeam", "params": BEAM},
        ],
        "connections": [["world.frame_b", "slider.frame_a"], ["slider.frame_b", "beam.frame_a"]],
        "solver": SOLVER,
    }


SCENES = [
    loaded("ForceXZTorqueXZ", "thesis test 1: clamped beam, 1000 N and 1000 N·m along world x "
           "and z at frame_b, no gravity", [1000, 0, 1000], [1000, 0, 1000], False),
    loaded("ForceYGTorqueY", "thesis test 2: 1000 N and 1000 N·m along world y at frame_b, "
           "gravity along −y", [0, 1000, 0], [0, 1000, 0], True),
    translation("TranslationX", [1, 0, 0]),
    translation("TranslationY", [0, 1, 0]),
    translation("TranslationZ", [0, 0, 1]),
    loaded("ReactionForces", "1000 N along world x, y and z at frame_b", [1000, 1000, 1000],
           [0, 0, 0], False),
    loaded("ReactionTorques", "1000 N·m about world x, y and z at frame_b", [0, 0, 0],
           [1000, 1000, 1000], False),
]

os.makedirs(OUT, exist_ok=True)
for scene in SCENES:
    with open(os.path.join(OUT, scene["name"] + ".json"), "w") as f:
        json.dump(scene, f, indent=2, ensure_ascii=False)
        f.write("\n")
print(f"wrote {len(SCENES)} scenes to {os.path.normpath(OUT)}")
