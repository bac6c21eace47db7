"""tests/app/mat_results.py FLEXFRAME WORKDIR SCENE

The MAT v4 result file as an independent reader sees it: flexframe writes the same run of the
thesis's first test, from its scene file, as CSV and as .mat; scipy.io.loadmat reads the .mat,
and its names and every value must equal the CSV's.
Then a run that fails part-way: its incomplete .mat must still be a readable file holding the
rows the command says it kept. Prints "mat results: all checks passed" at the end.
"""
import csv
import os
import subprocess
import sys

import numpy as np
import scipy.io

exe, work, scene = sys.argv[1], sys.argv[2], sys.argv[3]  # scene: ForceXZTorqueXZ.json
os.makedirs(work, exist_ok=True)


def run(*args, ok=True):
    p = subprocess.run([exe, *args], capture_output=True, text=True)
    if ok and p.returncode != 0:
        sys.exit(f"{' '.join(args)}: exit {p.returncode}\n{p.stderr}")
    return p


def columns(mat, key):
    """A text matrix stored one string per column (binTrans) -> list of strings."""
    a = mat[key]
    return ["".join(a[:, j]).rstrip() for j in range(a.shape[1])]


def check(cond, what):
    if not cond:
        sys.exit("mat results: " + what)


def read_csv(path):
    with open(path, newline="") as f:
        lines = list(csv.reader(f))  # RFC 4180: R.T[1,2] is quoted
    return lines[0], np.array([[float(v) for v in row] for row in lines[1:]])


model = ["run", scene, "--t-end", "0.05", "--dt-out", "1e-3"]
vars_ = ["--vars", "beam.frame_b.*", "beam.q[*]", "beam.E_el"]
csv_path, mat = os.path.join(work, "r.csv"), os.path.join(work, "r.mat")
run(*model, *vars_, "--out", csv_path)
run(*model, *vars_, "--out", mat)
header, data = read_csv(csv_path)

m = scipy.io.loadmat(mat, chars_as_strings=False)
# Aclass is the one text matrix with a string per row
aclass = ["".join(r).rstrip() for r in m["Aclass"]]
check(aclass == ["Atrajectory", "1.1", "", "binTrans"], f"Aclass is {aclass}")
names = columns(m, "name")
check(names == header, f"names {names[:4]}... differ from the CSV header {header[:4]}...")
desc = columns(m, "description")
check(len(desc) == len(names) and desc[0] == "Time in [s]", f"descriptions {desc[:2]}")
info = m["dataInfo"]
check(info.shape == (4, len(names)), f"dataInfo is {info.shape}, expected (4, {len(names)})")
check(list(info[:, 0]) == [0, 1, 0, -1], f"time's dataInfo is {list(info[:, 0])}")
for j in range(1, len(names)):
    check(list(info[:, j]) == [2, j + 1, 0, -1], f"{names[j]}'s dataInfo is {list(info[:, j])}")
d1, d2 = m["data_1"], m["data_2"]
check(d2.shape == (len(names), data.shape[0]),
      f"data_2 is {d2.shape}, expected ({len(names)}, {data.shape[0]})")
check(d1.shape == (1, 2) and d1[0, 0] == d2[0, 0] and d1[0, 1] == d2[0, -1],
      f"data_1 {d1} is not the time range of data_2")
# values: the CSV holds each double in its shortest exact form, so they must be identical; time
# is written with 15 significant digits (the grid's decimal times), hence 1e-14 relative
check(np.array_equal(d2[1:, :], data[:, 1:].T), "values differ from the CSV's: max "
      f"{np.max(np.abs(d2[1:, :] - data[:, 1:].T))}")
check(np.allclose(d2[0, :], data[:, 0], rtol=1e-14, atol=1e-15), "times differ from the CSV's")
check(np.any(d2[1:, -1] != 0.0), "the last column is all zeros")

# a run that fails part-way keeps a readable incomplete file
failing = os.path.join(work, "fail.mat")
p = run("run", "Pendulum", "--max-steps", "40", "--dt-out", "1e-3", "--out", failing, ok=False)
check(p.returncode == 3, f"the failing run exited {p.returncode}, expected 3")
part = os.path.join(work, "fail.incomplete.mat")
check(not os.path.exists(failing), "the failed run left a file named as if complete")
check(os.path.exists(part) and part in p.stderr, f"no {part} mentioned in: {p.stderr}")
kept = int(p.stderr.split("kept ")[1].split(" ")[0])
m = scipy.io.loadmat(part, chars_as_strings=False)
check(m["data_2"].shape[1] == kept, f"the incomplete file has {m['data_2'].shape[1]} columns, "
      f"the command said it kept {kept}")
check(m["data_1"][0, 1] == m["data_2"][0, -1], "the incomplete file's data_1 is stale")
print("mat results: all checks passed")
