#!/bin/sh
# tests/package/example_project.sh CMAKE BUILD_DIR EXAMPLES_DIR WORK_DIR LIBDIR [CXX_FLAGS]
#
# Installs the build in BUILD_DIR into WORK_DIR/prefix, checks what was installed, then
# configures, builds and runs the user project EXAMPLES_DIR against that prefix alone. Prints
# "example project: all checks passed" at the end; any failing step stops it with its reason.
set -eu
cmake=$1 build=$2 examples=$3 work=$4 libdir=$5 flags=${6:-}
fail() { echo "example project: $*" >&2; exit 1; }

rm -rf "$work"
"$cmake" --install "$build" --prefix "$work/prefix" > "$work.install.log" 2>&1 ||
  { cat "$work.install.log"; fail "cmake --install failed"; }
prefix=$work/prefix

# the package: config, version file, the umbrella header, and nothing of the solver's insides
for f in $libdir/cmake/flexframe/flexframeConfig.cmake \
         $libdir/cmake/flexframe/flexframeConfigVersion.cmake \
         $libdir/cmake/flexframe/flexframeTargets.cmake include/flexframe/flexframe.hpp \
         include/flexframe/version.hpp include/flexframe/core/dae.hpp \
         include/flexframe/components/dyn_beam.hpp include/flexframe/solver/ida_solver.hpp; do
  [ -f "$prefix/$f" ] || fail "the install has no $f"
done
if grep -rlE '#include [<"](ida/|sundials/|sunmatrix/|sunlinsol/|nvector/|klu\.h)' \
     "$prefix/include/flexframe"; then
  fail "installed headers include SUNDIALS or KLU, which are private to flexframe::solver"
fi
for f in assembler_internal.hpp sundials_handles.hpp klu.hpp newton.hpp; do
  [ -z "$(find "$prefix/include" -name "$f")" ] || fail "the private header $f was installed"
done

# a user project, configured against the prefix alone
"$cmake" -S "$examples" -B "$work/build" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS="-Wall -Wextra -Werror $flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$flags" ||
  fail "configuring examples/ against $prefix failed"
"$cmake" --build "$work/build" -j2 || fail "building examples/ failed"

# the README's pendulum prints its angle every 0.5 s, starting with "0 0.5"
"$work/build/pendulum" > "$work/pendulum.out" || fail "pendulum exited with $?"
head -n 1 "$work/pendulum.out" | grep -qx '0 0.5' ||
  fail "pendulum's first line is '$(head -n 1 "$work/pendulum.out")', not '0 0.5'"
# the flexible double pendulum checks its own energy balance (exit 1 if it does not hold)
(cd "$work" && "$work/build/double_pendulum") || fail "double_pendulum exited with $?"
header='time,shoulder.phi,elbow.phi,lower.frame_b.r_0[1],lower.frame_b.r_0[2],lower.frame_b.r_0[3]'
[ "$(head -n 1 "$work/double_pendulum.csv")" = "$header" ] ||
  fail "double_pendulum.csv's header is '$(head -n 1 "$work/double_pendulum.csv")', not '$header'"
echo "example project: all checks passed"
