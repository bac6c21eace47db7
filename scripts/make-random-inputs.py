#!/usr/bin/env python3
"""Writes tests/app/data/random_inputs.txt: random flexframe command lines for the replay test
(tests/app/random_inputs_test.cpp). Fixed seed, so the corpus is the same every time it is made;
the corpus itself is committed, and the test never runs this script.

Each line is one command line after `flexframe`. Values mix sensible ones, boundary cases (0,
negatives, tiny, huge), non-finite ones and non-numbers. Every run is kept short: --t-end stays
small and --max-steps at most 3000, so a valid case ends in a few seconds at worst.

    python3 scripts/make-random-inputs.py [COUNT]
"""
import random
import sys

SEED = 20261215
COUNT = int(sys.argv[1]) if len(sys.argv) > 1 else 240

BEAM = ["L", "h", "w", "E", "G", "rho", "nelm", "zeta", "f1", "f2", "scale"]
MODELS = {
    "Pendulum": ["phi0", "L", "m", "d"],
    "ReversedPendulum": ["phi0", "L", "m", "d"],
    "FreeFall": ["m", "Ixx", "Iyy", "Izz", "vx", "vy", "vz", "wx", "wy", "wz"],
    "SlidingMass": ["A", "f", "m"],
    "PendulumChain": ["n", "L", "m", "phi0"],
    "ForceXZTorqueXZ": BEAM,
    "ForceYGTorqueYReversed": BEAM,
    "TranslationY": BEAM,
    "ForceXZTorqueXZFlipped": BEAM,
    "FreeBeam": BEAM + ["spin", "bend"],
    "BeamChain": BEAM + ["k"],
    "TwoBeamsAndBody": BEAM,
}
BEAMS = {m for m, p in MODELS.items() if "nelm" in p}

SPECIAL = ["nan", "-nan", "inf", "-inf", "1e400", "-1e400", "1e-320", "0", "-0", "-1", "1e308",
           "abc", "", "1,5", "0x10", "1e", "--", "2.5", "1e-6", "3"]
SENSIBLE = {"nelm": ["1", "2", "3", "5", "8"], "n": ["1", "2", "4"], "k": ["1", "2", "3"],
            "zeta": ["0.02", "0.1", "0.5"], "scale": ["1e-3", "0.5", "-1", "2"],
            "phi0": ["-90", "10", "170", "179.9"]}


def value(rng, name, default_scale):
    r = rng.random()
    if r < 0.45:
        pool = SENSIBLE.get(name)
        if pool:
            return rng.choice(pool)
        return f"{default_scale * rng.choice([0.5, 1, 2, 10, 0.1]):g}"
    if r < 0.85:
        return rng.choice(SPECIAL)
    return f"{rng.uniform(-1e3, 1e3):.6g}"


def option(rng, flag):
    good = {"--t-end": ["0.001", "0.005", "0.01"], "--dt-out": ["1e-3", "5e-4", "0.002"],
            "--rtol": ["1e-6", "1e-8", "1e-4"], "--atol": ["1e-8", "1e-10", "1e-6"],
            "--max-step": ["1e-3", "1e-4"], "--max-steps": ["100", "3000"],
            "--max-rows": ["10", "1000", "100000"]}[flag]
    return rng.choice(good) if rng.random() < 0.6 else rng.choice(SPECIAL)


def quote(s):
    return "'" + s.replace("'", "'\\''") + "'"


def main():
    rng = random.Random(SEED)
    lines = []
    for _ in range(COUNT):
        model = rng.choice(list(MODELS))
        cmd = rng.choices(["run", "structure", "static"], weights=[7, 2, 1])[0]
        if cmd == "static" and model in ("FreeBeam", "FreeFall"):
            cmd = "run"
        args = [cmd, model]
        names = MODELS[model]
        for name in rng.sample(names, k=rng.randint(0, min(4, len(names)))):
            if rng.random() < 0.05:
                name = name + "x"  # an unknown name now and then
            args += ["--set", quote(f"{name}={value(rng, name, 1.0)}")]
        if cmd == "run":
            flags = ["--t-end", "--dt-out", "--rtol", "--atol", "--max-step", "--max-steps",
                     "--max-rows"]
            chosen = rng.sample(flags, k=rng.randint(0, 3))
            for flag in chosen:
                args += [flag, quote(option(rng, flag))]
            # keep every valid run short
            if "--t-end" not in chosen:
                args += ["--t-end", "0.005" if model in BEAMS else "0.5"]
            if "--max-steps" not in chosen:
                args += ["--max-steps", "3000"]
        if cmd == "static" and rng.random() < 0.3:
            args += ["--time", quote(rng.choice(SPECIAL + ["0", "0.5"]))]
        lines.append(" ".join(args))
    with open("tests/app/data/random_inputs.txt", "w") as f:
        f.write(f"# {COUNT} random command lines: scripts/make-random-inputs.py, seed {SEED}\n")
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
