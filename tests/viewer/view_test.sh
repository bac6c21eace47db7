#!/bin/sh
# `flexframe view` end to end: a run of two beams and a body, its page opened in headless
# Chromium (browser_test.js: WebGL renders, the animation advances, the screenshot is not blank,
# no network), and its VTK series read back by an XML parser (every count agrees with the data).
# Usage: view_test.sh FLEXFRAME NODE PYTHON3 SOURCE_DIR EMPTY_PAGE WORKDIR
set -eu
exe=$1 node=$2 python=$3 src=$4 empty=$5 work=$6
rm -rf "$work"
mkdir -p "$work"
"$exe" run TwoBeamsAndBody --t-end 0.1 --dt-out 0.002 --out "$work/r.csv" > "$work/run.log"
"$exe" view "$work/r.csv" --scale 50 --out "$work/page.html" --vtk "$work/vtk" > "$work/view.log"
grep -q "2 beams (82 points), 1 bodies" "$work/view.log" ||
  { echo "the page does not hold what the results do:"; cat "$work/view.log"; exit 1; }
"$node" "$src/tests/viewer/browser_test.js" "$work/page.html" "$work/shot.png" "$empty"
"$python" - "$work/vtk" <<'PY'
import sys, xml.etree.ElementTree as ET, os
d = sys.argv[1]
sets = ET.parse(os.path.join(d, "r.pvd")).getroot().findall("./Collection/DataSet")
assert len(sets) == 51, f"{len(sets)} time steps in r.pvd, expected 51"
times = [float(s.get("timestep")) for s in sets]
assert times == sorted(times) and abs(times[-1] - 0.1) < 1e-12, times[-3:]
for s in (sets[0], sets[-1]):
    piece = ET.parse(os.path.join(d, s.get("file"))).getroot().find("./PolyData/Piece")
    points = piece.find("./Points/DataArray").text.split()
    n = int(piece.get("NumberOfPoints"))
    assert len(points) == 3 * n, (len(points), n)
    for tag, count in (("Lines", "NumberOfLines"), ("Polys", "NumberOfPolys")):
        arrays = {a.get("Name"): [int(v) for v in a.text.split()] for a in piece.find(tag)}
        offsets, conn = arrays["offsets"], arrays["connectivity"]
        assert len(offsets) == int(piece.get(count)), tag
        assert offsets[-1] == len(conn) and max(conn) < n and min(conn) >= 0, tag
    parts = piece.find("./CellData/DataArray").text.split()
    assert len(parts) == int(piece.get("NumberOfLines")) + int(piece.get("NumberOfPolys"))
print("vtk ok:", len(sets), "steps")
PY
echo "view test: all checks passed"
